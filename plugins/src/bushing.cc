#include "bushing.h"

#include <cmath>
#include <limits>

#include "config.h"
#include "plugin.h"
#include "rigid.h"

namespace monorail {
namespace {

constexpr char kAttrTop[] = "top_site";
constexpr char kAttrBottom[] = "bottom_site";
constexpr char kAttrStiffness[] = "stiffness_N_per_m";
constexpr char kAttrDamping[] = "damping_Ns_per_m";
constexpr char kAttrRest[] = "rest_m";
constexpr char kAttrPreload[] = "preload_N";
constexpr const char* kAttributes[] = {kAttrTop, kAttrBottom, kAttrStiffness, kAttrDamping,
                                       kAttrRest, kAttrPreload};
constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

std::unique_ptr<Bushing> Bushing::Create(const mjModel* m, int instance) {
  Config c(m, instance, kName);
  std::unique_ptr<Bushing> b(new Bushing());
  b->top_site_ = c.Id(kAttrTop, mjOBJ_SITE);
  b->bottom_site_ = c.Id(kAttrBottom, mjOBJ_SITE);
  auto k = c.Numbers(kAttrStiffness, 3, 0.0, kInf);
  auto damping = c.Numbers(kAttrDamping, 3, 0.0, kInf);
  auto rest = c.Numbers(kAttrRest, 3, -100.0, 100.0);
  auto preload = c.Numbers(kAttrPreload, 3, -1e9, 1e9);
  if (!c.Report()) return nullptr;
  for (int i = 0; i < 3; ++i) {
    b->stiffness_[i] = k[i];
    b->damping_[i] = damping[i];
    b->rest_[i] = rest[i];
    b->preload_[i] = preload[i];
  }
  b->top_body_ = m->site_bodyid[b->top_site_];
  b->bottom_body_ = m->site_bodyid[b->bottom_site_];
  b->sensor_ = InstanceSensor(m, instance);
  return b;
}

void Bushing::Evaluate(const mjModel* m, const mjData* d, mjtNum out[9],
                       mjtNum force_world[3], mjtNum midpoint[3]) const {
  const mjtNum* pt = d->site_xpos + 3 * top_site_;
  const mjtNum* pb = d->site_xpos + 3 * bottom_site_;
  const mjtNum* R = d->xmat + 9 * bottom_body_;
  mjtNum vt[3], vb[3], dw[3], dv[3];
  PointVelocity(m, d, top_body_, pt, vt);
  PointVelocity(m, d, bottom_body_, pb, vb);
  for (int k = 0; k < 3; ++k) {
    dw[k] = pt[k] - pb[k];
    dv[k] = vt[k] - vb[k];
  }
  mjtNum fl[3];
  for (int k = 0; k < 3; ++k) {
    // bottom-body axes: column k of the rotation
    mjtNum dk = R[k] * dw[0] + R[3 + k] * dw[1] + R[6 + k] * dw[2] - rest_[k];
    mjtNum vk = R[k] * dv[0] + R[3 + k] * dv[1] + R[6 + k] * dv[2];
    fl[k] = -stiffness_[k] * dk - damping_[k] * vk + preload_[k];
    out[k] = dk;
    out[3 + k] = vk;
    out[6 + k] = fl[k];
  }
  force_world[0] = R[0] * fl[0] + R[1] * fl[1] + R[2] * fl[2];
  force_world[1] = R[3] * fl[0] + R[4] * fl[1] + R[5] * fl[2];
  force_world[2] = R[6] * fl[0] + R[7] * fl[1] + R[8] * fl[2];
  for (int k = 0; k < 3; ++k) midpoint[k] = 0.5 * (pt[k] + pb[k]);
}

void Bushing::Compute(const mjModel* m, mjData* d, int, int capability_bit) {
  if (capability_bit & mjPLUGIN_PASSIVE) {
    mjtNum f[3], mid[3];
    Evaluate(m, d, out_, f, mid);
    const mjtNum zero[3] = {0, 0, 0};
    const mjtNum minus[3] = {-f[0], -f[1], -f[2]};
    ApplyForce(m, d, top_body_, mid, f, zero);
    ApplyForce(m, d, bottom_body_, mid, minus, zero);
    PublishSensor(m, d, sensor_, out_, kSensorDim);
  }
  if (capability_bit & mjPLUGIN_SENSOR) PublishSensor(m, d, sensor_, out_, kSensorDim);
}

void Bushing::RegisterPlugin() {
  mjpPlugin plugin = PassiveSensor<Bushing>(kAttributes);
  FixedSizes<Bushing>(&plugin);
  Register<Bushing>(&plugin);
}

}  // namespace monorail
