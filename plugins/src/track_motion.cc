#include "track_motion.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "config.h"
#include "plugin.h"
#include "rigid.h"

namespace monorail {
namespace {

constexpr char kAttrBodies[] = "bodies";
constexpr char kAttrAccelerometers[] = "accelerometers";
constexpr const char* kAttributes[] = {Guideway::kFileAttribute, Guideway::kStraightAttribute,
                                       kAttrBodies, kAttrAccelerometers};

int Count(const char* text) { return text ? static_cast<int>(Words(text).size()) : 0; }

// accelerometers "-" (none) or sensor names
int AccelCount(const mjModel* m, int instance) {
  const char* text = mj_getPluginConfig(m, instance, kAttrAccelerometers);
  return text && std::string(text) == "-" ? 0 : Count(text);
}

int SensorDim(const mjModel* m, int instance) {
  return TrackMotion::kPerBody * Count(mj_getPluginConfig(m, instance, kAttrBodies)) +
         TrackMotion::kPerAccel * AccelCount(m, instance) + 1;
}

}  // namespace

std::unique_ptr<TrackMotion> TrackMotion::Create(const mjModel* m, int instance) {
  Config c(m, instance, kName);
  std::unique_ptr<TrackMotion> t(new TrackMotion());
  t->body_ = c.Ids(kAttrBodies, mjOBJ_BODY);
  if (c.Text(kAttrAccelerometers) != "-") {
    for (int s : c.Ids(kAttrAccelerometers, mjOBJ_SENSOR)) {
      if (!c.ok()) break;
      if (m->sensor_type[s] != mjSENS_ACCELEROMETER) {
        c.Fail(kAttrAccelerometers, std::string("sensor '") + (m->names + m->name_sensoradr[s]) +
                                        "' is not an accelerometer");
      }
      t->accel_.push_back(s);
    }
  }
  t->guideway_ = Guideway::Configured(&c);
  if (!c.Report()) return nullptr;
  t->sensor_ = InstanceSensor(m, instance);
  t->out_.assign(SensorDim(m, instance), 0.0);
  t->next_.assign(kStatesPerBody * t->body_.size(), 0.0);
  return t;
}

void TrackMotion::Reset(mjtNum* state) const {
  for (size_t i = 0; i < next_.size(); ++i) state[i] = 0.0;  // Newton from station 0
}

void TrackMotion::Compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  if (!(capability_bit & mjPLUGIN_SENSOR)) return;
  const mjtNum* state = d->plugin_state + m->plugin_stateadr[instance];
  int nb = static_cast<int>(body_.size());
  double* out = out_.data();
  double axes[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // the first body's t, ey, ez (rows)
  int status = -1;
  for (int i = 0; i < nb; ++i) {
    int b = body_[i];
    const mjtNum* p = d->xpos + 3 * b;
    double tr[Guideway::kProjection];
    double* o = out + kPerBody * i;
    next_[2 * i] = state[2 * i];
    next_[2 * i + 1] = state[2 * i + 1];
    bool finite = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
    if (!finite || !guideway_->Project(p[0], p[1], p[2], state[2 * i],
                                       static_cast<int>(state[2 * i + 1]), tr)) {
      if (status < 0) status = i;
      std::fill(o, o + kPerBody, 0.0);
      continue;
    }
    next_[2 * i] = tr[0];
    next_[2 * i + 1] = tr[7];
    double t[3], ey[3], ez[3];
    Guideway::TrackAxes(tr, t, ey, ez);
    // rel = T^T R: rel[r][k] = (axis r) . (column k of R); R row-major in xmat
    const mjtNum* R = d->xmat + 9 * b;
    auto rel = [&](const double* axis, int k) {
      return axis[0] * R[k] + axis[1] * R[3 + k] + axis[2] * R[6 + k];
    };
    o[0] = tr[0];
    o[1] = tr[1];
    o[2] = tr[2];
    o[3] = std::atan2(rel(ez, 1), rel(ez, 2));
    o[4] = -std::asin(std::clamp(rel(ez, 0), -1.0, 1.0));
    o[5] = std::atan2(rel(ey, 0), rel(t, 0));
    if (i == 0) {
      for (int k = 0; k < 3; ++k) {
        axes[k] = t[k];
        axes[3 + k] = ey[k];
        axes[6 + k] = ez[k];
      }
    }
  }
  double* acc = out + kPerBody * nb;
  for (size_t j = 0; j < accel_.size(); ++j) {
    int s = accel_[j];
    const mjtNum* a = d->sensordata + m->sensor_adr[s];  // site frame
    const mjtNum* S = d->site_xmat + 9 * m->sensor_objid[s];
    double w[3];  // world frame
    for (int k = 0; k < 3; ++k) w[k] = S[3 * k] * a[0] + S[3 * k + 1] * a[1] + S[3 * k + 2] * a[2];
    for (int r = 0; r < 3; ++r) {
      acc[kPerAccel * j + r] = axes[3 * r] * w[0] + axes[3 * r + 1] * w[1] + axes[3 * r + 2] * w[2];
    }
  }
  out[out_.size() - 1] = status;
  PublishSensor(m, d, sensor_, out, static_cast<int>(out_.size()));
}

void TrackMotion::Advance(const mjModel* m, mjData* d, int instance) const {
  StoreState(m, d, instance, next_.data(), static_cast<int>(next_.size()));
}

void TrackMotion::RegisterPlugin() {
  mjpPlugin plugin = Descriptor<TrackMotion>(mjPLUGIN_SENSOR, mjSTAGE_ACC, kAttributes);
  plugin.nstate = +[](const mjModel* m, int instance) {
    return kStatesPerBody * Count(mj_getPluginConfig(m, instance, kAttrBodies));
  };
  plugin.nsensordata = +[](const mjModel* m, int instance, int) {
    return SensorDim(m, instance);
  };
  RegisterStateful<TrackMotion>(&plugin);
}

}  // namespace monorail
