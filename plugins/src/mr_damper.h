// monorail.mr_damper: a semi-active MR damper as an actuator on a tendon between its two ends.
//
// One instance per damper, one actuator per instance. ctrl is the commanded voltage [V];
// the transmission is a spatial tendon from the damper's top site to its bottom site, so
// actuator_length is the distance of the ends and actuator_velocity its rate (the LVDT:
// stroke = length - installed_length_m, extension positive). The actuator force is the
// force PUSHING THE ENDS APART (MuJoCo's tendon force raises the length), i.e. minus the
// damper tension f of thesis eq. 2.6 (the sign convention of monorail_sim/dampers/set.py).
//
// Models (the numpy references are monorail_sim/dampers/lugre.py, bouc_wen.py, coil.py):
//   lugre     modified LuGre, thesis eq. 2.6-2.7, exact z update for the stroke rate held
//             over the step; the first-order voltage lag of eq. 3.3 (exact, held command)
//   bouc_wen  Spencer et al. (1997), implicit sub-stepped update (bouc_wen.py)
// and for both the coil L di/dt = v - R i (exact), its power v i and energy (thesis eq. 5.1).
//
// Time stepping (as MRDamperSet.step): the command is clipped to [0, v_max] (a non-finite
// command counts as 0 V), the states advance over the step [t, t + dt] with the stroke rate
// of t, and the force is that of the END-OF-STEP states. `compute` evaluates this advance
// without writing it (a pure function of qpos, qvel, ctrl and the plugin state); `advance`
// repeats it from the same inputs (actuator_length / _velocity and ctrl still hold the
// step's values) and writes the new states. Every dynamic state is in d->plugin_state.
// An actuator in a group disabled by opt.disableactuator is the damper removed: force 0,
// states held.
//
// Attributes (units in the names; all numbers required, finite, in range):
//   model                      "lugre" or "bouc_wen"
//   v_max_V                    largest driver voltage, > 0
//   force_scale                factor on every force coefficient of the model, > 0
//   installed_length_m         end-to-end distance at zero stroke, > 0
//   coil_resistance_ohm > 0, coil_inductance_H >= 0
//   lugre:    sigma_a_N_per_m, sigma_0_N_per_m_V, sigma_1_Ns_per_m, sigma_2_Ns_per_m,
//             sigma_b_Ns_per_m_V (>= 0), a0_per_m (> 0), lag_time_constant_s (>= 0)
//   bouc_wen: alpha_a_N_per_m, alpha_b_N_per_m_V, c0a_Ns_per_m (> 0), c0b_Ns_per_m_V,
//             c1a_Ns_per_m (> 0), c1b_Ns_per_m_V, k0_N_per_m, k1_N_per_m (>= 0), x0_m,
//             gamma_per_m_n (>= |beta|), beta_per_m_n, A (> 0), n (>= 1), eta_per_s (> 0)
//   (the published coefficients; the plugin multiplies the force ones by force_scale)
// State (kStateDim per instance, in this order): z [m], y [m] (Bouc-Wen; 0 for LuGre),
// applied voltage [V] (after the lag), coil current [A], energy since reset [J], clipped
// steps [-], power v i at the end of the last step [W].
#ifndef MONORAIL_PLUGINS_MR_DAMPER_H_
#define MONORAIL_PLUGINS_MR_DAMPER_H_

#include <memory>

#include <mujoco/mujoco.h>

namespace monorail {

class MRDamper {
 public:
  static constexpr char kName[] = "monorail.mr_damper";
  enum State { kZ, kY, kVoltage, kCurrent, kEnergy, kClipped, kPower, kStateDim };
  enum Model { kLuGre, kBoucWen };

  // Scaled coefficients of both models; only those of `model` are set.
  struct Params {
    Model model = kLuGre;
    double v_max = 0, installed_length = 0, resistance = 0, inductance = 0;
    // LuGre
    double sigma_a = 0, sigma_0 = 0, sigma_1 = 0, sigma_2 = 0, sigma_b = 0, a0 = 0, tau = 0;
    // Bouc-Wen
    double alpha_a = 0, alpha_b = 0, c0a = 0, c0b = 0, c1a = 0, c1b = 0, k0 = 0, k1 = 0;
    double x0 = 0, gamma = 0, beta = 0, A = 0, n = 0, eta = 0;
  };

  // The numbers of an instance's attributes after "model", in attribute-list order.
  enum Number {
    kVmax, kScale, kLength, kResistance, kInductance,
    kSigmaA, kSigma0, kSigma1, kSigma2, kSigmaB, kA0, kLag,
    kAlphaA, kAlphaB, kC0a, kC0b, kC1a, kC1b, kK0, kK1, kX0, kGamma, kBeta, kAParam,
    kNParam, kEta, kNumbers
  };
  // Scaled coefficients from the attribute numbers (unused ones of the other model ignored).
  static Params MakeParams(Model model, const double values[kNumbers]);

  static std::unique_ptr<MRDamper> Create(const mjModel* m, int instance);
  static void RegisterPlugin();

  // The factors of a step of length dt that do not depend on the state: the coil's
  // -expm1(-dt L/R) and the voltage lag's exp(-dt / tau).
  struct Decays {
    double dt = -1, coil_rise = 0, lag = 0;
  };
  static Decays MakeDecays(const Params& p, double dt);

  // One step of length k.dt from `state` (not modified) with the stroke x [m], its rate xd
  // [m/s] and the raw command v [V]: the new state in `next`, the push-apart force [N]
  // returned. Pure.
  static double Step(const Params& p, const Decays& k, const double state[kStateDim],
                     double x, double xd, double v, double next[kStateDim]);

  void Compute(const mjModel* m, mjData* d, int instance) const;
  void Advance(const mjModel* m, mjData* d, int instance) const;

 private:
  MRDamper() = default;
  bool Removed(const mjModel* m) const;
  // The step from the inputs and state in d: `compute` keeps it, `advance` (the same
  // inputs, the same state) takes the kept one instead of repeating it.
  double Evaluate(const mjModel* m, const mjData* d, int instance) const;
  Params p_;
  int actuator_ = -1;
  mutable Decays decays_;
  mutable double inputs_[3 + kStateDim] = {0}, next_[kStateDim] = {0}, force_ = 0;
  mutable bool kept_ = false;
};

}  // namespace monorail

#endif  // MONORAIL_PLUGINS_MR_DAMPER_H_
