// The numeric kernels of the skyhook and QLF controllers (controllers/skyhook.py,
// controllers/qlf.py): the body-motion filter bank and its estimator, and one QLF sample.
// Compiled with the plugins so that a run pays no JIT compile; called through ctypes on
// the controllers' own arrays (float64, C-contiguous), with the same arithmetic as the
// equations of those modules, operation for operation.
#include <algorithm>
#include <cmath>
#include <cstdint>

#define MONORAIL_EXPORT extern "C" __attribute__((visibility("default")))

namespace {
constexpr int kFilterStates = 5;  // skyhook.motion_filter's order
constexpr int kMaxIdentified = 16;
}  // namespace

// x_i <- Ad x_i + B u_i for each of n signals (x (n, 5), Ad (5, 5), B (5), u (n)).
MONORAIL_EXPORT void monorail_bank_step(int n, double* x, const double* Ad, const double* B,
                                        const double* u) {
  double tmp[kFilterStates];
  for (int i = 0; i < n; ++i) {
    double* xi = x + i * kFilterStates;
    for (int r = 0; r < kFilterStates; ++r) {
      double acc = B[r] * u[i];
      for (int c = 0; c < kFilterStates; ++c) acc += Ad[r * kFilterStates + c] * xi[c];
      tmp[r] = acc;
    }
    for (int r = 0; r < kFilterStates; ++r) xi[r] = tmp[r];
  }
}

// out_i = c . x_i for each of n signals.
MONORAIL_EXPORT void monorail_bank_output(int n, const double* x, const double* c,
                                          double* out) {
  for (int i = 0; i < n; ++i) {
    double acc = 0.0;
    for (int j = 0; j < kFilterStates; ++j) acc += c[j] * x[i * kFilterStates + j];
    out[i] = acc;
  }
}

// out = G (x c): one filter output of each of ns signals, mapped to nd dampers (G (nd, ns)).
static void BankCombine(int nd, int ns, const double* G, const double* x, const double* c,
                        double* out) {
  for (int d = 0; d < nd; ++d) {
    double acc = 0.0;
    for (int i = 0; i < ns; ++i) {
      double y = 0.0;
      for (int j = 0; j < kFilterStates; ++j) y += c[j] * x[i * kFilterStates + j];
      acc += G[d * ns + i] * y;
    }
    out[d] = acc;
  }
}

// The estimator's filter inputs (nu of them): the na accelerometer channels less gravity
// and the tilt of the body roll from the nr strokes, then (nu > na) the stroke-rate
// increments / dt (0 before the first reading); last_rate updated.
static void EstimatorInputs(int na, int nr, int nu, const double* a, const double* stroke,
                            const double* rate, const double* gravity, const double* tilt,
                            const double* roll, double* last_rate, int started, double dt,
                            double* u) {
  double phi = 0.0;
  for (int j = 0; j < nr; ++j) phi += roll[j] * stroke[j];
  for (int j = 0; j < na; ++j) u[j] = a[j] - gravity[j] - tilt[j] * phi;
  if (nu > na) {
    for (int j = 0; j < nr; ++j) {
      u[na + j] = started ? (rate[j] - last_rate[j]) / dt : 0.0;
      last_rate[j] = rate[j];
    }
  }
}

// One sample of the body-motion estimator (controllers/skyhook.py BodyMotionEstimator
// .update): its filter inputs, the bank's step, and the position, velocity and
// acceleration of every damper (outputs 2, 3, 4 of the bank combined by G), in one call.
// sizes = (na, nr, nu, nd, started); arrays = a, stroke, rate, gravity, tilt, roll,
// last_rate, u, bank x, Ad, B, G, C (5 outputs x 5 states), position, velocity,
// acceleration.
MONORAIL_EXPORT void monorail_estimator_update(const int* sizes, double dt,
                                               void* const* arrays) {
  auto a = [&](int k) { return static_cast<double*>(arrays[k]); };
  int na = sizes[0], nr = sizes[1], nu = sizes[2], nd = sizes[3];
  EstimatorInputs(na, nr, nu, a(0), a(1), a(2), a(3), a(4), a(5), a(6), sizes[4], dt, a(7));
  monorail_bank_step(nu, a(8), a(9), a(10), a(7));
  for (int k = 2; k <= 4; ++k) {
    BankCombine(nd, nu, a(11), a(8), a(12) + k * kFilterStates, a(13 + k - 2));
  }
}

// One QLF sample of n dampers (controllers/qlf.py, _qlf_step's arrays and order): est,
// gain, initial, lo, hi (n, ne); P (n, ni, ni); identified (ni) columns of est; Fy (2 +
// ni, n) filtered strokes and regressors; zeta (3, n); rho (5, n); x, xd, Fa, S, Sd, K, z,
// voltage, r_out, clipped (n). Returns 0, -1 for an identifier larger than the kernel's.
namespace {
int QlfStep(int n, int ne, int ni, const int64_t* identified, const double* x, const double* xd,
            const double* Fa, const double* S, const double* Sd, const double* Fy, double alpha,
            double T, double a0, double v_max, double lam, int track, int identify,
            double forget, double P0, const double* K, const double* gain,
            const double* initial, const double* lo, const double* hi, double* est, double* P,
            double* z, double* zeta, double* rho, double* voltage, double* r_out,
            double* clipped) {
  if (ni > kMaxIdentified) return -1;
  (void)S;
  double w[kMaxIdentified], pr[kMaxIdentified], Pw[kMaxIdentified];
  for (int i = 0; i < n; ++i) {
    double* e = est + i * ne;
    const double* g = gain + i * ne;
    const double* init = initial + i * ne;
    double* Pi = P + i * ni * ni;
    double sd = Sd[i];
    double asd = std::fabs(sd);
    // observer (eq. 4.32), exact for the held rate, to the end of the coming sample
    double kz = a0 * asd * T;
    double rise = -std::expm1(-kz);
    double zs = sd > 0.0 ? 1.0 : (sd < 0.0 ? -1.0 : 0.0);
    z[i] = z[i] + (zs / a0 - z[i]) * rise;
    double zh = z[i];
    double m_h = e[0], k_h = e[1], c_h = e[2];
    double t11 = e[3], t12 = e[4], t13 = e[5], t21 = e[6], t22 = e[7];
    double r = xd[i] + alpha * x[i];
    r_out[i] = r;
    double psi0 = alpha * xd[i], psi1 = -Fy[i], psi2 = -Fy[n + i];
    double z1 = zeta[i], z2 = zeta[n + i], z3 = zeta[2 * n + i];
    // eq. 4.10 with H = -1: the tension the loop asks for, then the voltage
    double target = K[i] * r + m_h * psi0 + k_h * psi1 + c_h * psi2;
    double a = t11 * (zh + z1) - t13 * asd * (zh + z3) + t21 * sd;
    double b = t12 * (zh + z2) + t22 * sd;
    if (std::fabs(b) < 1e-9) b = b < 0.0 ? -1e-9 : 1e-9;  // "artificially removed from zero"
    double v_eq = (target - a) / b;
    double v = std::min(std::max(v_eq, 0.0), v_max);
    bool ok = v == v_eq;
    if (!ok) clipped[i] += 1.0;
    voltage[i] = v;
    double hr = -r;
    // tracking laws (eq. 4.38 with z2 -> r, h -> H = -1), where eq. 4.10 held as it stands
    if (track && ok) {
      e[0] += T * g[0] * psi0 * r;
      e[1] += T * g[1] * psi1 * r;
      e[2] += T * g[2] * psi2 * r;
      e[3] += T * g[3] * (zh + z1) * hr;
      e[4] += T * g[4] * v * (zh + z2) * hr;
      e[5] -= T * g[5] * asd * (zh + z3) * hr;
      e[6] += T * g[6] * sd * hr;
      e[7] += T * g[7] * sd * v * hr;
    }
    // auxiliary filters, eq. 4.40, exact for the decay over the sample
    double decay = std::exp(-kz);
    double hold = T * (kz > 1e-12 ? rise / kz : 1.0);
    zeta[i] = z1 * decay + lam * hr * hold;
    zeta[n + i] = z2 * decay + lam * v * hr * hold;
    zeta[2 * n + i] = z3 * decay - lam * asd * hr * hold;
    // identifier: recursive least squares with forgetting, in relative units
    if (identify) {
      double m0 = init[0];
      for (int j = 0; j < ni; ++j) {
        int col = static_cast<int>(identified[j]);
        double reg = j == 0 ? Fa[i] : Fy[(1 + j) * n + i];
        w[j] = reg * init[col] / m0;
        pr[j] = e[col] / init[col];
      }
      double y = -(e[1] * Fy[i] + e[2] * Fy[n + i]) / m0;
      double err = y;
      for (int j = 0; j < ni; ++j) err -= w[j] * pr[j];
      double den = forget;
      for (int j = 0; j < ni; ++j) {
        double acc = 0.0;
        for (int k = 0; k < ni; ++k) acc += Pi[j * ni + k] * w[k];
        Pw[j] = acc;
        den += w[j] * acc;
      }
      double big = 0.0;
      for (int j = 0; j < ni; ++j) {
        pr[j] += Pw[j] / den * err;
        for (int k = 0; k < ni; ++k) Pi[j * ni + k] = (Pi[j * ni + k] - Pw[j] * Pw[k] / den) / forget;
        big = std::max(big, Pi[j * ni + j]);
      }
      if (big > P0) {  // bounded covariance: no wind-up while the road does not excite
        double f = P0 / big;
        for (int j = 0; j < ni * ni; ++j) Pi[j] *= f;
      }
      for (int j = 0; j < ni; ++j) {
        int col = static_cast<int>(identified[j]);
        e[col] = pr[j] * init[col];
      }
    }
    // projection onto the bounds
    for (int j = 0; j < ne; ++j) e[j] = std::min(std::max(e[j], lo[i * ne + j]), hi[i * ne + j]);
    // damper regressors of this sample, for the next sample's identifier row
    rho[i] = zh;
    rho[n + i] = v * zh;
    rho[2 * n + i] = -asd * zh;
    rho[3 * n + i] = sd;
    rho[4 * n + i] = sd * v;
  }
  return 0;
}
}  // namespace

// One QLF sample with its operands packed (ctypes converts 3 arguments a call in 0.5 us,
// 33 in 6): sizes = (n, ne, ni, track, identify); numbers = (alpha, T, a0, v_max, lam,
// forget, P0); arrays = identified, then x, xd, Fa, S, Sd, Fy, K, gain, initial, lo, hi,
// est, P, z, zeta, rho, voltage, r_out, clipped (QlfStep's order).
MONORAIL_EXPORT int monorail_qlf_step(const int* sizes, const double* numbers,
                                      void* const* arrays) {
  auto a = [&](int k) { return static_cast<double*>(arrays[k]); };
  return QlfStep(sizes[0], sizes[1], sizes[2], static_cast<const int64_t*>(arrays[0]), a(1),
                 a(2), a(3), a(4), a(5), a(6), numbers[0], numbers[1], numbers[2], numbers[3],
                 numbers[4], sizes[3], sizes[4], numbers[5], numbers[6], a(7), a(8), a(9),
                 a(10), a(11), a(12), a(13), a(14), a(15), a(16), a(17), a(18), a(19));
}

// Second-order sections (n_sections, 6) [b0 b1 b2 1 a1 a2] over n samples, in place in x,
// from the states zi (n_sections, 2), which end as the final states: the transposed direct
// form II of scipy.signal.sosfilt, for monorail_sim/metrics/iso2631.py.
MONORAIL_EXPORT void monorail_sosfilt(int n_sections, const double* sos, int n, double* x,
                                      double* zi) {
  for (int i = 0; i < n; ++i) {
    double cur = x[i];
    for (int s = 0; s < n_sections; ++s) {
      const double* c = sos + 6 * s;
      double* z = zi + 2 * s;
      double next = c[0] * cur + z[0];
      z[0] = c[1] * cur - c[4] * next + z[1];
      z[1] = c[2] * cur - c[5] * next;
      cur = next;
    }
    x[i] = cur;
  }
}
