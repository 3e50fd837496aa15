// A C interface to the plugins' own physics, for the tests (through ctypes) to hold it to
// the numpy references on arbitrary inputs, edge cases included, without a MuJoCo model.
#include <cstring>
#include <memory>
#include <string>

#include "guideway.h"
#include "tires/tire_model.h"

#define MONORAIL_EXPORT extern "C" __attribute__((visibility("default")))

// Forces of n tires of model `name` with parameters p (n_params long): out is
// (5, n): Fn, Fx, Fy, Mz, contact (0/1). Returns 0, -1 for an unknown model, -2 for a
// parameter vector of the wrong length.
MONORAIL_EXPORT int monorail_tire_forces(const char* name, const double* p, int n_params,
                                         int n, const double* delta, const double* rate,
                                         const double* alpha, const double* kappa,
                                         double* out) {
  const monorail::TireModel* model = monorail::FindTireModel(name);
  if (!model) return -1;
  if (n_params != model->n_params) return -2;
  for (int i = 0; i < n; ++i) {
    monorail::TireOutput f = model->forces(p, delta[i], rate[i], alpha[i], kappa[i]);
    out[i] = f.Fn;
    out[n + i] = f.Fx;
    out[2 * n + i] = f.Fy;
    out[3 * n + i] = f.Mz;
    out[4 * n + i] = f.contact ? 1.0 : 0.0;
  }
  return 0;
}

// Slip relaxation of n states over dt with relaxation length sigma [m]: out = u(t + dt).
MONORAIL_EXPORT void monorail_relax_slip(int n, const double* u, const double* v_slip,
                                         const double* v_roll, double sigma, double dt,
                                         double* out) {
  for (int i = 0; i < n; ++i) {
    double speed = v_roll[i] < 0 ? -v_roll[i] : v_roll[i];
    out[i] = monorail::RelaxSlip(u[i], v_slip[i], speed / sigma, dt);
  }
}

// Project n world points (n, 3) onto the guideway of file `path` from station guesses:
// out is (n, 4): station s, y and z in the canted track frame [m], converged (0/1).
// Returns 0, or -1 when the file does not load.
MONORAIL_EXPORT int monorail_project(const char* path, int n, const double* points,
                                     const double* s_guess, double* out) {
  std::string error;
  std::shared_ptr<const monorail::Guideway> g = monorail::Guideway::Load(path, &error);
  if (!g) return -1;
  double p[monorail::Guideway::kProjection];
  for (int i = 0; i < n; ++i) {
    bool ok = g->Project(points[3 * i], points[3 * i + 1], points[3 * i + 2], s_guess[i],
                         g->Locate(s_guess[i], 0), p);
    out[4 * i] = p[0];
    out[4 * i + 1] = p[1];
    out[4 * i + 2] = p[2];
    out[4 * i + 3] = ok ? 1.0 : 0.0;
  }
  return 0;
}
