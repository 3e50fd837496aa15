// Tire models of the guideway-contact plugin: a pure function of the tire's parameters,
// its radial deflection and rate and its slips, to the contact forces. No state, no
// allocation. Frames: the contact frame of plugins/src/guideway_contact.h (n outward from
// the beam, x rolling direction, y = n x x).
//
// A new tire model is one .cc file in this folder defining a TireForces function, and one
// line in the table of registry.cc naming it.
#ifndef MONORAIL_PLUGINS_TIRES_TIRE_MODEL_H_
#define MONORAIL_PLUGINS_TIRES_TIRE_MODEL_H_

#include <cmath>
#include <string>

namespace monorail {

// Parameter layout shared by every model (monorail_sim/tires/kernels.py):
// p[0] radial stiffness [N/m], p[1] radial damping [N s/m], p[2] cornering stiffness
// [N/rad], p[3] aligning stiffness [N m/rad], p[4] longitudinal stiffness [N],
// p[5] friction coefficient [-], then the model's own.
enum TireParam { kRadialStiffness = 0, kRadialDamping, kCornering, kAligning,
                 kLongitudinal, kFriction, kCommonParams };

struct TireOutput {
  double Fn, Fx, Fy, Mz;  // normal, longitudinal, lateral force [N], aligning moment [N m]
  bool contact;           // deflection > 0
};

// delta [m] compression positive, delta_rate [m/s], slip_angle [rad], slip_ratio [-].
typedef TireOutput (*TireForces)(const double* p, double delta, double delta_rate,
                                 double slip_angle, double slip_ratio);

struct TireModel {
  const char* name;
  int n_params;  // total length of p
  TireForces forces;
};

// The model registered under `name`, or null.
const TireModel* FindTireModel(const std::string& name);
// Names of every registered model, comma separated (for error messages).
std::string TireModelNames();

// Unilateral spring-damper, thesis eq. 2.2: never pulling.
inline double NormalForce(double delta, double delta_rate, double k, double c) {
  if (delta > 0.0) {
    double f = k * delta + c * delta_rate;
    if (f > 0.0) return f;
  }
  return 0.0;
}

// Slip relaxation (monorail_sim/tires/slip.py): exact step of du/dt = v_slip - rate u for
// inputs held over dt, rate = |v_roll| / sigma; finite at standstill (rate 0).
inline double RelaxSlip(double u, double v_slip, double rate, double dt) {
  double x = rate * dt;
  if (x > 0.0) return u * std::exp(-x) + v_slip * dt * (-std::expm1(-x) / x);
  return u + v_slip * dt;
}

// RelaxSlip of two slips at one rate (a tire's lateral and longitudinal slip when their
// relaxation lengths agree): the same numbers, one exp and one expm1 for both.
inline void RelaxSlips(double rate, double dt, double u1, double v1, double* out1, double u2,
                       double v2, double* out2) {
  double x = rate * dt;
  if (x > 0.0) {
    double e = std::exp(-x), q = -std::expm1(-x) / x;
    *out1 = u1 * e + v1 * dt * q;
    *out2 = u2 * e + v2 * dt * q;
  } else {
    *out1 = u1 + v1 * dt;
    *out2 = u2 + v2 * dt;
  }
}

inline double Sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

}  // namespace monorail

#endif  // MONORAIL_PLUGINS_TIRES_TIRE_MODEL_H_
