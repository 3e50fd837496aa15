#include "crosswind.h"

#include <algorithm>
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
constexpr char kAttrRho[] = "air_density_kg_per_m3";
constexpr char kAttrArea[] = "area_m2";
constexpr char kAttrLength[] = "length_m";
constexpr char kAttrBeta[] = "beta_deg";
constexpr char kAttrTable[] = "coefficients";
constexpr char kAttrTolerance[] = "tolerance_deg";
constexpr char kAttrSpeed[] = "speed_m_per_s";
constexpr char kAttrDirection[] = "direction_deg";
constexpr char kAttrMoving[] = "include_vehicle_speed";
constexpr char kAttrRunStart[] = "run_start_s";
constexpr char kAttrGust[] = "gust_profile";
constexpr char kAttrPeak[] = "gust_peak_m_per_s";
constexpr char kAttrStart[] = "gust_start_s";
constexpr char kAttrDuration[] = "gust_duration_s";
constexpr char kAttrDecay[] = "gust_decay";
constexpr const char* kAttributes[] = {
    kAttrBody, kAttrFile, kAttrRho, kAttrArea, kAttrLength, kAttrBeta, kAttrTable,
    kAttrTolerance, kAttrSpeed, kAttrDirection, kAttrMoving, kAttrRunStart, kAttrGust,
    kAttrPeak, kAttrStart, kAttrDuration, kAttrDecay};
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRadToDeg = 180.0 / M_PI;
// mirror sign of each coefficient for a wind from the right (left-right symmetric body)
constexpr double kOdd[6] = {0, 1, 0, 1, 0, 1};
// sign of each load along the body axes: drag Cx is positive rearward
constexpr double kAxisSign[6] = {-1, 1, 1, 1, 1, 1};

}  // namespace

std::unique_ptr<Crosswind> Crosswind::Create(const mjModel* m, int instance) {
  Config c(m, instance, kName);
  std::unique_ptr<Crosswind> w(new Crosswind());
  w->body_ = c.Id(kAttrBody, mjOBJ_BODY);
  std::string file = c.Text(kAttrFile);
  double rho = c.Number(kAttrRho, 1e-12, kInf);
  std::vector<double> area = c.Numbers(kAttrArea, 6, 1e-12, kInf);
  double length = c.Number(kAttrLength, 1e-12, kInf);
  w->beta_ = c.List(kAttrBeta, 1, 0.0, 180.0);
  for (size_t i = 1; c.ok() && i < w->beta_.size(); ++i) {
    if (!(w->beta_[i] > w->beta_[i - 1])) c.Fail(kAttrBeta, "must increase strictly");
  }
  int n = static_cast<int>(w->beta_.size());
  w->table_ = c.Numbers(kAttrTable, 6 * std::max(n, 1), -1e6, 1e6);
  double tolerance = c.Number(kAttrTolerance, 0.0, 180.0);
  w->speed_ = c.Number(kAttrSpeed, 0.0, 1e3);
  double direction = c.Number(kAttrDirection, -1e6, 1e6);
  w->moving_ = c.Integer(kAttrMoving, 0, 1);
  w->run_start_ = c.Number(kAttrRunStart, -1e9, 1e9);
  std::string gust = c.Text(kAttrGust);
  if (c.ok() && gust == "chinese_hat") {
    w->gust_ = true;
    w->peak_ = c.Number(kAttrPeak, 0.0, 1e3);
    w->start_ = c.Number(kAttrStart, -1e9, 1e9);
    w->duration_ = c.Number(kAttrDuration, 1e-12, 1e9);
    w->decay_ = c.Number(kAttrDecay, 1e-12, 1e3);
    if (c.ok() && !(w->peak_ > w->speed_)) {
      c.Fail(kAttrPeak, "must exceed the mean speed " + std::to_string(w->speed_) + " m/s");
    }
  } else if (c.ok() && gust == "none") {
    for (const char* key : {kAttrPeak, kAttrStart, kAttrDuration, kAttrDecay}) {
      if (c.Has(key)) c.Fail(key, "only with gust_profile chinese_hat");
    }
  } else if (c.ok()) {
    c.Fail(kAttrGust, "unknown gust profile '" + gust + "' (expected none or chinese_hat)");
  }
  if (c.ok()) {
    std::string error;
    w->guideway_ = Guideway::Load(file, &error);
    if (!w->guideway_) c.Fail(kAttrFile, error);
  }
  if (!c.Report()) return nullptr;
  double arm[6] = {1, 1, 1, length, length, length};
  for (int k = 0; k < 6; ++k) w->scale_[k] = 0.5 * rho * area[k] * arm[k] * kAxisSign[k];
  w->active_ = w->speed_ > 0.0 || w->gust_;
  w->lo_ = w->beta_.front() - tolerance;
  w->hi_ = w->beta_.back() + tolerance;
  double phi = direction * (M_PI / 180.0);
  w->cos_ = std::cos(phi);
  w->sin_ = std::sin(phi);
  w->sensor_ = InstanceSensor(m, instance);
  return w;
}

double Crosswind::SpeedAt(double t) const {
  if (!gust_ || !(start_ < t && t < start_ + duration_)) return speed_;
  double half = 0.5 * duration_;
  double tau = std::fabs((t - start_ - half) / half);
  double floor = std::exp(-decay_);
  double g = tau <= 1.0 ? (std::exp(-decay_ * std::min(tau, 1.0)) - floor) / (1.0 - floor) : 0.0;
  return speed_ + (peak_ - speed_) * g;
}

void Crosswind::Loads(double t, double h, const double v[3], const double R[9],
                      double force[3], double moment[3], double* v_rel, double* beta_deg,
                      double* ground) const {
  double u_ground = SpeedAt(t);
  *ground = u_ground;
  double ch = std::cos(h), sh = std::sin(h);
  double wx = -u_ground * (ch * cos_ - sh * sin_);
  double wy = -u_ground * (sh * cos_ + ch * sin_);
  double rel[3] = {wx - v[0] * moving_, wy - v[1] * moving_, -(v[2] * moving_)};
  double u[3];
  for (int j = 0; j < 3; ++j) u[j] = R[j] * rel[0] + R[3 + j] * rel[1] + R[6 + j] * rel[2];
  double v2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
  double loads[6] = {0, 0, 0, 0, 0, 0};
  *v_rel = std::sqrt(v2);
  *beta_deg = 0.0;
  // no wind (speed 0, no gust): no aerodynamic load at all, the body's own drag included
  if (!active_) *v_rel = 0.0;
  if (active_ && v2 != 0.0) {
    double beta = std::atan2(std::fabs(u[1]), -u[0]) * kRadToDeg;
    *beta_deg = beta;
    int n = static_cast<int>(beta_.size());
    const double* c0 = table_.data();
    const double* c1 = c0;
    double wgt = 0.0;
    if (n > 1) {
      double bc = std::min(std::max(beta, beta_[0]), beta_[n - 1]);
      int k = static_cast<int>(std::upper_bound(beta_.begin(), beta_.end(), bc) -
                               beta_.begin()) - 1;
      k = std::min(std::max(k, 0), n - 2);
      wgt = (bc - beta_[k]) / (beta_[k + 1] - beta_[k]);
      c0 = table_.data() + 6 * k;
      c1 = c0 + 6;
    }
    // from the left: -u_y > 0; exactly head-on or tail-on: no odd loads
    double side = u[1] != 0.0 ? -std::copysign(1.0, u[1]) : 0.0;
    for (int k = 0; k < 6; ++k) {
      double coef = n > 1 ? c0[k] * (1.0 - wgt) + c1[k] * wgt : c0[k];
      double mirror = 1.0 + (side - 1.0) * kOdd[k];
      loads[k] = scale_[k] * v2 * coef * mirror;
    }
  }
  for (int i = 0; i < 3; ++i) {
    force[i] = R[3 * i] * loads[0] + R[3 * i + 1] * loads[1] + R[3 * i + 2] * loads[2];
    moment[i] = R[3 * i] * loads[3] + R[3 * i + 1] * loads[4] + R[3 * i + 2] * loads[5];
  }
}

void Crosswind::Reset(mjtNum* state) const {
  state[0] = 0.0;  // Newton starts at station 0 (the run-in's start)
  state[1] = 0.0;
  state[2] = -1.0;  // no uncovered yaw angle yet
}

void Crosswind::Compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  if (capability_bit & mjPLUGIN_PASSIVE) {
    const mjtNum* state = d->plugin_state + m->plugin_stateadr[instance];
    const mjtNum* p = d->xipos + 3 * body_;
    double tr[Guideway::kProjection];
    for (int k = 0; k < kStates; ++k) next_[k] = state[k];
    for (double& o : out_) o = 0.0;
    out_[9] = state[2];
    // off the route the run stops on the contact plugin's status: no load meanwhile
    if (guideway_->Project(p[0], p[1], p[2], state[0], static_cast<int>(state[1]), tr)) {
      next_[0] = tr[0];
      next_[1] = tr[7];
      // the car body is the root of its subtree: cvel's linear part is its COM velocity
      const mjtNum* v = d->cvel + 6 * body_ + 3;
      double force[3], moment[3];
      Loads(d->time - run_start_, tr[3], v, d->xmat + 9 * body_, force, moment, &out_[6],
            &out_[7], &out_[8]);
      if (out_[6] > 0.0 && (out_[7] < lo_ || out_[7] > hi_) && state[2] < 0.0) {
        next_[2] = out_[7];
        out_[9] = out_[7];
      }
      const mjtNum* com = d->xipos + 3 * body_;
      ApplyForce(m, d, body_, com, force, moment);
      for (int k = 0; k < 3; ++k) {
        out_[k] = force[k];
        out_[3 + k] = moment[k];
      }
    }
    PublishSensor(m, d, sensor_, out_, kSensorDim);
  }
  if (capability_bit & mjPLUGIN_SENSOR) PublishSensor(m, d, sensor_, out_, kSensorDim);
}

void Crosswind::Advance(const mjModel* m, mjData* d, int instance) const {
  StoreState(m, d, instance, next_, kStates);
}

void Crosswind::RegisterPlugin() {
  mjpPlugin plugin = PassiveSensor<Crosswind>(kAttributes);
  FixedSizes<Crosswind>(&plugin);
  RegisterStateful<Crosswind>(&plugin);
}

}  // namespace monorail
