#include "mr_damper.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "config.h"
#include "plugin.h"

namespace monorail {
namespace {

constexpr char kAttrModel[] = "model";
constexpr char kAttrVmax[] = "v_max_V";
constexpr char kAttrScale[] = "force_scale";
constexpr char kAttrLength[] = "installed_length_m";
constexpr char kAttrR[] = "coil_resistance_ohm";
constexpr char kAttrL[] = "coil_inductance_H";
// LuGre, thesis Table 2.1 (published, unscaled)
constexpr char kAttrSigmaA[] = "sigma_a_N_per_m";
constexpr char kAttrSigma0[] = "sigma_0_N_per_m_V";
constexpr char kAttrSigma1[] = "sigma_1_Ns_per_m";
constexpr char kAttrSigma2[] = "sigma_2_Ns_per_m";
constexpr char kAttrSigmaB[] = "sigma_b_Ns_per_m_V";
constexpr char kAttrA0[] = "a0_per_m";
constexpr char kAttrLag[] = "lag_time_constant_s";
// Bouc-Wen, Spencer et al. 1997 Table 1 (published, unscaled)
constexpr char kAttrAlphaA[] = "alpha_a_N_per_m";
constexpr char kAttrAlphaB[] = "alpha_b_N_per_m_V";
constexpr char kAttrC0a[] = "c0a_Ns_per_m";
constexpr char kAttrC0b[] = "c0b_Ns_per_m_V";
constexpr char kAttrC1a[] = "c1a_Ns_per_m";
constexpr char kAttrC1b[] = "c1b_Ns_per_m_V";
constexpr char kAttrK0[] = "k0_N_per_m";
constexpr char kAttrK1[] = "k1_N_per_m";
constexpr char kAttrX0[] = "x0_m";
constexpr char kAttrGamma[] = "gamma_per_m_n";
constexpr char kAttrBeta[] = "beta_per_m_n";
constexpr char kAttrA[] = "A";
constexpr char kAttrN[] = "n";
constexpr char kAttrEta[] = "eta_per_s";

constexpr const char* kLuGreKeys[] = {kAttrSigmaA, kAttrSigma0, kAttrSigma1, kAttrSigma2,
                                  kAttrSigmaB, kAttrA0, kAttrLag};
constexpr const char* kBoucWenKeys[] = {kAttrAlphaA, kAttrAlphaB, kAttrC0a, kAttrC0b, kAttrC1a,
                                    kAttrC1b, kAttrK0, kAttrK1, kAttrX0, kAttrGamma,
                                    kAttrBeta, kAttrA, kAttrN, kAttrEta};
constexpr const char* kAttributes[] = {
    kAttrModel, kAttrVmax, kAttrScale, kAttrLength, kAttrR, kAttrL,
    kAttrSigmaA, kAttrSigma0, kAttrSigma1, kAttrSigma2, kAttrSigmaB, kAttrA0, kAttrLag,
    kAttrAlphaA, kAttrAlphaB, kAttrC0a, kAttrC0b, kAttrC1a, kAttrC1b, kAttrK0, kAttrK1,
    kAttrX0, kAttrGamma, kAttrBeta, kAttrA, kAttrN, kAttrEta};
static_assert(sizeof(kAttributes) / sizeof(kAttributes[0]) == 1 + MRDamper::kNumbers,
              "one attribute per number, after the model");
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTiny = std::numeric_limits<double>::min();

// Bouc-Wen sub-stepping and Newton iteration: the constants of monorail_sim/dampers/bouc_wen.py
// (see its module docstring for why).
constexpr int kMaxSubsteps = 2000;
constexpr double kStiffLimit = 1.0;
constexpr double kCouplingLimit = 0.5;
constexpr double kNewtonTol = 1e-14;
constexpr int kNewtonMaxIt = 60;

double Sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

double BwRate(const MRDamper::Params& p, double zeta, double w) {
  double az = std::fabs(zeta);
  return -p.gamma * std::fabs(w) * zeta * std::pow(az, p.n - 1.0) -
         p.beta * w * std::pow(az, p.n) + p.A * w;
}

// Backward Euler zeta = z + h g(zeta, w): safeguarded Newton (bouc_wen.z_implicit).
double BwImplicit(const MRDamper::Params& p, double z, double w, double h, double tol) {
  double explicit_z = z + h * BwRate(p, z, w);
  double lo = std::min(z, explicit_z), hi = std::max(z, explicit_z);
  double zeta = explicit_z;
  if (!(hi > lo)) return zeta;
  for (int it = 0; it < kNewtonMaxIt; ++it) {
    double az = std::fabs(zeta);
    double res = zeta - z - h * BwRate(p, zeta, w);
    double dg = -p.n * std::pow(az, p.n - 1.0) *
                (p.gamma * std::fabs(w) + p.beta * w * Sign(zeta));
    double slope = 1.0 - h * dg;
    if (res > 0.0) {
      hi = zeta;
    } else if (res < 0.0) {
      lo = zeta;
    } else {
      break;
    }
    double step = res / slope;
    double next = zeta - step;
    if (std::fabs(step) <= tol) {
      zeta = std::min(std::max(next, lo), hi);
      break;
    }
    if (next <= lo || next >= hi) next = 0.5 * (lo + hi);
    zeta = next;
  }
  return zeta;
}

}  // namespace

MRDamper::Params MRDamper::MakeParams(Model model, const double v[kNumbers]) {
  Params p;
  p.model = model;
  p.v_max = v[kVmax];
  p.installed_length = v[kLength];
  p.resistance = v[kResistance];
  p.inductance = v[kInductance];
  const double s = v[kScale];
  // the force coefficients times force_scale (DamperParams.lugre_scaled / bouc_wen_scaled)
  p.sigma_a = s * v[kSigmaA], p.sigma_0 = s * v[kSigma0], p.sigma_1 = s * v[kSigma1];
  p.sigma_2 = s * v[kSigma2], p.sigma_b = s * v[kSigmaB];
  p.a0 = v[kA0], p.tau = v[kLag];
  p.alpha_a = s * v[kAlphaA], p.alpha_b = s * v[kAlphaB], p.c0a = s * v[kC0a];
  p.c0b = s * v[kC0b], p.c1a = s * v[kC1a], p.c1b = s * v[kC1b];
  p.k0 = s * v[kK0], p.k1 = s * v[kK1];
  p.x0 = v[kX0], p.gamma = v[kGamma], p.beta = v[kBeta], p.A = v[kAParam], p.n = v[kNParam];
  p.eta = v[kEta];
  return p;
}

MRDamper::Decays MRDamper::MakeDecays(const Params& p, double dt) {
  Decays k;
  k.dt = dt;
  double tau_e = p.inductance / p.resistance;
  k.coil_rise = tau_e > 0.0 ? -std::expm1(-dt / tau_e) : 1.0;
  k.lag = p.tau > 0.0 ? std::exp(-dt / p.tau) : 0.0;
  return k;
}

double MRDamper::Step(const Params& p, const Decays& k, const double s[kStateDim], double x,
                      double xd, double v, double out[kStateDim]) {
  const double dt = k.dt;
  for (int k = 0; k < kStateDim; ++k) out[k] = s[k];
  // clip the command (a non-finite one is 0 V); every clipped step is counted
  double vc = std::isfinite(v) ? std::min(std::max(v, 0.0), p.v_max) : 0.0;
  if (vc != v) out[kClipped] += 1.0;
  // coil, exact for the held voltage (coil.coil_step)
  double tau_e = p.inductance / p.resistance;
  double i_inf = vc / p.resistance;
  double current = s[kCurrent];
  if (tau_e > 0.0) {
    double rise = k.coil_rise;
    out[kEnergy] += vc * (i_inf * dt + (current - i_inf) * tau_e * rise);
    current = i_inf + (current - i_inf) * (1.0 - rise);
  } else {
    out[kEnergy] += vc * i_inf * dt;
    current = i_inf;
  }
  out[kCurrent] = current;
  out[kPower] = vc * current;

  if (p.model == kLuGre) {
    // voltage lag (eq. 3.3) and the exact z update of eq. 2.7 (lugre.z_update)
    double decay = k.lag;
    double va = vc + (s[kVoltage] - vc) * decay;
    double rise = -std::expm1(-p.a0 * std::fabs(xd) * dt);
    double z = s[kZ] + (Sign(xd) / p.a0 - s[kZ]) * rise;
    double zd = xd - p.a0 * std::fabs(xd) * z;
    out[kVoltage] = va;
    out[kZ] = z;
    // eq. 2.6: the tension; the actuator pushes apart
    return -(p.sigma_a * z + p.sigma_0 * z * va + p.sigma_1 * zd + p.sigma_2 * xd +
             p.sigma_b * xd * va);
  }

  // Bouc-Wen (bouc_wen.step for one damper)
  double u = s[kVoltage], z = s[kZ], y = s[kY];
  double z_max = std::pow(p.A / (p.gamma + p.beta), 1.0 / p.n);
  double alpha_max = p.alpha_a + p.alpha_b * p.v_max;
  double c_min = p.c0a + p.c1a;
  double al = p.alpha_a + p.alpha_b * u, c0 = p.c0a + p.c0b * u, c1 = p.c1a + p.c1b * u;
  double yd0 = (al * z + c0 * xd + p.k0 * (x - y)) / (c0 + c1);
  double w_max = std::fabs(xd) + std::fabs(yd0) + alpha_max * z_max / c_min;
  double stiff = p.n * (p.gamma + std::fabs(p.beta)) * std::pow(z_max, p.n - 1.0) * w_max;
  double coupling = p.A * alpha_max / c_min;
  double mf = std::ceil(dt * std::max(stiff / kStiffLimit, coupling / kCouplingLimit));
  int m = static_cast<int>(std::min(std::max(mf, 1.0), static_cast<double>(kMaxSubsteps)));
  double h = dt / m;
  double decay = std::exp(-p.eta * h);
  double tol = kNewtonTol * z_max;
  double xk = x;
  for (int k = 0; k < m; ++k) {
    al = p.alpha_a + p.alpha_b * u;
    c0 = p.c0a + p.c0b * u;
    c1 = p.c1a + p.c1b * u;
    double w = xd - (al * z + c0 * xd + p.k0 * (xk - y)) / (c0 + c1);
    u = vc + (u - vc) * decay;
    al = p.alpha_a + p.alpha_b * u;
    c0 = p.c0a + p.c0b * u;
    c1 = p.c1a + p.c1b * u;
    double c = c0 + c1;
    z = BwImplicit(p, z, w, h, tol);
    xk = x + xd * (h * (k + 1));
    y = (y + h / c * (al * z + c0 * xd + p.k0 * xk)) / (1.0 + h * p.k0 / c);
  }
  out[kVoltage] = u;
  out[kZ] = z;
  out[kY] = y;
  al = p.alpha_a + p.alpha_b * u;
  c0 = p.c0a + p.c0b * u;
  c1 = p.c1a + p.c1b * u;
  double yd = (al * z + c0 * xd + p.k0 * (xk - y)) / (c0 + c1);
  return -(c1 * yd + p.k1 * (xk - p.x0));
}

std::unique_ptr<MRDamper> MRDamper::Create(const mjModel* m, int instance) {
  Config c(m, instance, kName);
  std::unique_ptr<MRDamper> dm(new MRDamper());
  Params& p = dm->p_;
  std::string model = c.Text(kAttrModel);
  const char* const* other = nullptr;
  int n_other = 0;
  if (model == "lugre") {
    p.model = kLuGre;
    other = kBoucWenKeys, n_other = sizeof(kBoucWenKeys) / sizeof(kBoucWenKeys[0]);
  } else if (model == "bouc_wen") {
    p.model = kBoucWen;
    other = kLuGreKeys, n_other = sizeof(kLuGreKeys) / sizeof(kLuGreKeys[0]);
  } else if (c.ok()) {
    c.Fail(kAttrModel, "expected 'lugre' or 'bouc_wen', got '" + model + "'");
  }
  // a key of the other model is a mistake, not something to ignore
  for (int k = 0; k < n_other; ++k) {
    const char* value = mj_getPluginConfig(m, instance, other[k]);
    if (value && value[0]) c.Fail(other[k], "not a parameter of model '" + model + "'");
  }
  // every number in attribute-list order (kAttributes after "model"), then one builder
  double v[kNumbers] = {0};
  v[kVmax] = c.Number(kAttrVmax, kTiny, kInf);
  v[kScale] = c.Number(kAttrScale, kTiny, kInf);
  v[kLength] = c.Number(kAttrLength, kTiny, kInf);
  v[kResistance] = c.Number(kAttrR, kTiny, kInf);
  v[kInductance] = c.Number(kAttrL, 0.0, kInf);
  if (p.model == kLuGre && c.ok()) {
    v[kSigmaA] = c.Number(kAttrSigmaA, 0.0, kInf);
    v[kSigma0] = c.Number(kAttrSigma0, 0.0, kInf);
    v[kSigma1] = c.Number(kAttrSigma1, 0.0, kInf);
    v[kSigma2] = c.Number(kAttrSigma2, 0.0, kInf);
    v[kSigmaB] = c.Number(kAttrSigmaB, 0.0, kInf);
    v[kA0] = c.Number(kAttrA0, kTiny, kInf);
    v[kLag] = c.Number(kAttrLag, 0.0, kInf);
  } else if (p.model == kBoucWen && c.ok()) {
    v[kAlphaA] = c.Number(kAttrAlphaA, 0.0, kInf);
    v[kAlphaB] = c.Number(kAttrAlphaB, 0.0, kInf);
    v[kC0a] = c.Number(kAttrC0a, kTiny, kInf);
    v[kC0b] = c.Number(kAttrC0b, 0.0, kInf);
    v[kC1a] = c.Number(kAttrC1a, kTiny, kInf);
    v[kC1b] = c.Number(kAttrC1b, 0.0, kInf);
    v[kK0] = c.Number(kAttrK0, 0.0, kInf);
    v[kK1] = c.Number(kAttrK1, 0.0, kInf);
    v[kX0] = c.Number(kAttrX0, -kInf, kInf);
    v[kBeta] = c.Number(kAttrBeta, -kInf, kInf);
    v[kGamma] = c.Number(kAttrGamma, 0.0, kInf);
    v[kAParam] = c.Number(kAttrA, kTiny, kInf);
    v[kNParam] = c.Number(kAttrN, 1.0, kInf);
    v[kEta] = c.Number(kAttrEta, kTiny, kInf);
    if (c.ok() && v[kGamma] < std::fabs(v[kBeta])) {
      c.Fail(kAttrGamma, "must be >= |beta| for a bounded hysteresis and the implicit update");
    }
  }
  p = MakeParams(p.model, v);
  // exactly one actuator, on a tendon
  for (int i = 0; i < m->nu; ++i) {
    if (m->actuator_plugin[i] != instance) continue;
    if (dm->actuator_ >= 0) c.Fail("actuator", "the instance drives more than one actuator");
    dm->actuator_ = i;
  }
  if (c.ok() && dm->actuator_ < 0) c.Fail("actuator", "no actuator uses this instance");
  if (c.ok() && m->actuator_trntype[dm->actuator_] != mjTRN_TENDON) {
    c.Fail("actuator", "the transmission must be a tendon between the damper's ends");
  }
  if (!c.Report()) return nullptr;
  return dm;
}

bool MRDamper::Removed(const mjModel* m) const {
  int group = m->actuator_group[actuator_];
  return group >= 0 && group <= 30 && (m->opt.disableactuator & (1 << group));
}

double MRDamper::Evaluate(const mjModel* m, const mjData* d, int instance) const {
  const mjtNum* state = d->plugin_state + m->plugin_stateadr[instance];
  double in[3 + kStateDim] = {d->actuator_length[actuator_] - p_.installed_length,
                              d->actuator_velocity[actuator_], d->ctrl[actuator_]};
  for (int j = 0; j < kStateDim; ++j) in[3 + j] = state[j];
  if (decays_.dt != m->opt.timestep) {
    decays_ = MakeDecays(p_, m->opt.timestep);
    kept_ = false;
  }
  bool same = kept_;
  for (int j = 0; same && j < 3 + kStateDim; ++j) same = in[j] == inputs_[j];
  if (!same) {
    force_ = Step(p_, decays_, state, in[0], in[1], in[2], next_);
    for (int j = 0; j < 3 + kStateDim; ++j) inputs_[j] = in[j];
    kept_ = true;
  }
  return force_;
}

void MRDamper::Compute(const mjModel* m, mjData* d, int instance) const {
  if (Removed(m)) {
    d->actuator_force[actuator_] = 0.0;
    return;
  }
  d->actuator_force[actuator_] = Evaluate(m, d, instance);
}

void MRDamper::Advance(const mjModel* m, mjData* d, int instance) const {
  if (Removed(m)) return;
  Evaluate(m, d, instance);
  mju_copy(d->plugin_state + m->plugin_stateadr[instance], next_, kStateDim);
}

void MRDamper::RegisterPlugin() {
  mjpPlugin plugin = Descriptor<MRDamper>(mjPLUGIN_ACTUATOR, mjSTAGE_VEL, kAttributes);
  plugin.nstate = +[](const mjModel*, int) { return static_cast<int>(kStateDim); };
  plugin.nsensordata = +[](const mjModel*, int, int) { return 0; };
  SetObjectLifetime<MRDamper>(&plugin);
  // every state starts at zero: no hysteresis, no field, no current, nothing counted
  plugin.reset = +[](const mjModel*, mjtNum* plugin_state, void*, int) {
    mju_zero(plugin_state, kStateDim);
  };
  plugin.compute = +[](const mjModel* m, mjData* d, int instance, int capability_bit) {
    if (capability_bit & mjPLUGIN_ACTUATOR) {
      Instance<MRDamper>(d, instance)->Compute(m, d, instance);
    }
  };
  plugin.advance = +[](const mjModel* m, mjData* d, int instance) {
    Instance<MRDamper>(d, instance)->Advance(m, d, instance);
  };
  mjp_registerPlugin(&plugin);
}

}  // namespace monorail

// One step of n dampers of one model, for the reduced models' MRDamperSet (ctypes): the
// plugin's own physics. model 0 LuGre, 1 Bouc-Wen; `values` the attributes after "model"
// in attribute-list order (monorail_sim.dampers.actuator.ATTRIBUTES[1:]); stroke, rate,
// voltage (n); state (n x 7, the plugin state's layout) advanced in place; force (n)
// push-apart. Returns -1, or the first damper whose input is not finite (nothing changed).
extern "C" __attribute__((visibility("default"))) int monorail_mr_damper_step(
    int model, const double* values, int n, const double* stroke, const double* rate,
    const double* voltage, double dt, double* state, double* force) {
  using monorail::MRDamper;
  for (int i = 0; i < n; ++i) {
    bool finite = std::isfinite(rate[i]) && std::isfinite(voltage[i]) &&
                  (model == MRDamper::kLuGre || std::isfinite(stroke[i]));
    if (!finite) return i;
  }
  MRDamper::Params p = MRDamper::MakeParams(
      model == 1 ? MRDamper::kBoucWen : MRDamper::kLuGre, values);
  MRDamper::Decays decays = MRDamper::MakeDecays(p, dt);
  for (int i = 0; i < n; ++i) {
    double* s = state + MRDamper::kStateDim * i;
    double next[MRDamper::kStateDim];
    force[i] = MRDamper::Step(p, decays, s, stroke[i], rate[i], voltage[i], next);
    for (int k = 0; k < MRDamper::kStateDim; ++k) s[k] = next[k];
  }
  return -1;
}
