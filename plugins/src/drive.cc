#include "drive.h"

#include <cmath>
#include <limits>
#include <string>

#include "config.h"
#include "plugin.h"
#include "rigid.h"

namespace monorail {
namespace {

constexpr char kAttrBody[] = "body";
constexpr char kAttrFile[] = "guideway_file";
constexpr char kAttrJoints[] = "joints";
constexpr char kAttrSpeed[] = "speed_m_per_s";
constexpr char kAttrKp[] = "speed_gain_per_s";
constexpr char kAttrKi[] = "integral_gain_per_s2";
constexpr char kAttrRadius[] = "wheel_radius_m";
constexpr char kAttrTraction[] = "traction";
constexpr const char* kAttributes[] = {kAttrBody, kAttrFile, kAttrJoints, kAttrSpeed, kAttrKp,
                                       kAttrKi, kAttrRadius, kAttrTraction};
constexpr double kInf = std::numeric_limits<double>::infinity();

inline double Sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

}  // namespace

std::unique_ptr<Drive> Drive::Create(const mjModel* m, int instance) {
  Config c(m, instance, kName);
  std::unique_ptr<Drive> dr(new Drive());
  dr->body_ = c.Id(kAttrBody, mjOBJ_BODY);
  std::string file = c.Text(kAttrFile);
  for (int j : c.Ids(kAttrJoints, mjOBJ_JOINT)) {
    if (!c.ok()) break;
    if (m->jnt_type[j] != mjJNT_HINGE) {
      c.Fail(kAttrJoints, std::string("joint '") + (m->names + m->name_jntadr[j]) +
                              "' is not a hinge");
    }
    dr->dof_.push_back(m->jnt_dofadr[j]);
  }
  dr->target_ = c.Number(kAttrSpeed, 0.0, 1e3);
  double kp = c.Number(kAttrKp, 0.0, kInf);
  double ki = c.Number(kAttrKi, 0.0, kInf);
  double radius = c.Number(kAttrRadius, 1e-6, 100.0);
  dr->traction_ = c.Integer(kAttrTraction, 0, 1) == 1;
  if (c.ok()) {
    std::string error;
    dr->guideway_ = Guideway::Load(file, &error);
    if (!dr->guideway_) c.Fail(kAttrFile, error);
  }
  if (!c.Report()) return nullptr;
  double mass = 0.0;
  for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
  dr->kp_ = mass * kp;
  dr->ki_ = mass * ki;
  dr->arm_ = radius / static_cast<double>(dr->dof_.size());
  dr->sensor_ = InstanceSensor(m, instance);
  return dr;
}

void Drive::Reset(mjtNum* state) const {
  for (int k = 0; k < kStates; ++k) state[k] = 0.0;  // I = 0, Newton from station 0
}

void Drive::Compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  if (capability_bit & mjPLUGIN_PASSIVE) {
    const mjtNum* state = d->plugin_state + m->plugin_stateadr[instance];
    for (int k = 0; k < kStates; ++k) next_[k] = state[k];
    out_[0] = out_[1] = 0.0;
    const mjtNum* p = d->xipos + 3 * body_;
    double tr[Guideway::kProjection];
    // off the route the run stops on the contact plugin's status: no traction meanwhile
    if (guideway_->Project(p[0], p[1], p[2], state[1], static_cast<int>(state[2]), tr)) {
      next_[1] = tr[0];
      next_[2] = tr[7];
      // the car body is the root of its subtree: cvel's linear part is its COM velocity
      const mjtNum* v = d->cvel + 6 * body_ + 3;
      double speed = tr[8] * v[0] + tr[9] * v[1];
      out_[0] = speed;
      if (traction_) {
        double error = target_ - speed;
        next_[0] = state[0] + error * m->opt.timestep;
        double force = kp_ * error + ki_ * next_[0];
        out_[1] = force;
        for (int dof : dof_) d->qfrc_passive[dof] += (force * arm_) * Sign(d->qvel[dof]);
      }
    }
    PublishSensor(m, d, sensor_, out_, kSensorDim);
  }
  if (capability_bit & mjPLUGIN_SENSOR) PublishSensor(m, d, sensor_, out_, kSensorDim);
}

void Drive::Advance(const mjModel* m, mjData* d, int instance) const {
  StoreState(m, d, instance, next_, kStates);
}

void Drive::RegisterPlugin() {
  mjpPlugin plugin = PassiveSensor<Drive>(kAttributes);
  FixedSizes<Drive>(&plugin);
  RegisterStateful<Drive>(&plugin);
}

}  // namespace monorail
