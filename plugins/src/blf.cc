// One sample of the BLF controller's loops (controllers/blf.py, thesis Sec. 4.2): the
// controller's numeric kernel, compiled with the plugins so that a run pays no JIT
// compile. controllers/blf.py holds the equations, their derivation and the departures
// from the thesis; this is the same arithmetic, operation for operation, on its arrays
// (through ctypes).
//
// The arrays, all float64 C-contiguous but cnt (int64), n loops, ne estimates, N the
// velocity filter's order: a, S, Sd (n) this sample's acceleration, stroke, stroke rate;
// c (14) the constants (kDt ... kVmax, blf.py's _DT ...); est, lo, hi (n, ne); gain (ne);
// q (n, 2, N); Ad (n, N, N); Bd, cq (n, N); st (n, kStates); cnt (n, 2); v (n) out;
// mass (n) and log (n, ne + 6) out: the logged values of BLF.internal_values.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace {

enum Constant { kDt, kA0, kLag, kDecay2, kGain2, kKappa1, kKappa2, kK1, kEps, kM1, kM2, kMu,
                kMargin, kVmax };
// columns of the per-loop state matrix (blf.py _ZHAT ... _FDES)
enum StateColumn { kZhat = 0, kZ1 = 1, kZbar2 = 2, kZeta = 3, kV = 6, kVapp = 7, kRate = 8,
                   kAprev = 9, kZ2 = 10, kFdes = 11, kStates = 12 };
constexpr int kMaxOrder = 16;
constexpr int kMaxEstimates = 16;

// h of eq. 4.15-4.16 and its time derivative (blf._filter_rate).
void FilterRate(double s, double sd, double eps, double K1, double m1, double m2, double* h,
                double* hdot) {
  double out = std::fabs(s) - m1;
  if (out <= 0.0) {
    *h = eps;
    *hdot = 0.0;
    return;
  }
  double sign = s > 0.0 ? 1.0 : -1.0;
  double r = out / m2;
  *h = eps + K1 * (r * r);
  *hdot = K1 * 2.0 * out / (m2 * m2) * sign * sd;
}

inline double Clip(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

// Returns 0, or -1 if the sizes exceed the kernel's fixed work arrays.
int BlfStep(int init, int n, int ne, int order, const double* a, const double* S,
            const double* Sd, const double* c, double* est, const double* lo, const double* hi,
            const double* gain, double* q, const double* Ad, const double* Bd, const double* cq,
            double* st, int64_t* cnt, double* v_out, const double* mass, double* log) {
  if (order < 1 || order > kMaxOrder || ne != 8 || ne > kMaxEstimates) return -1;
  const double dt = c[kDt], a0 = c[kA0], m1 = c[kM1];
  double qn[kMaxOrder], reg[kMaxEstimates];
  for (int i = 0; i < n; ++i) {
    double ai = a[i], si = S[i], sdi = Sd[i];
    double* e = est + i * ne;
    double* s = st + i * kStates;
    double* qi = q + i * 2 * order;
    const double* A = Ad + i * order * order;
    const double* B = Bd + i * order;
    const double* C = cq + i * order;
    if (init) {
      // at rest: filters steady for the reading, the constant term such that the model
      // predicts it
      for (int j = 0; j < 2 * order; ++j) qi[j] = 0.0;
      qi[0] = ai / C[0];
      qi[order] = sdi / C[0];
      e[2] = Clip(ai + e[0] * si + e[1] * sdi, lo[i * ne + 2], hi[i * ne + 2]);
      s[kZ1] = si, s[kAprev] = ai, s[kRate] = sdi, s[kZbar2] = 0.0;
      for (int j = 0; j < 3; ++j) s[kZeta + j] = 0.0;
    } else {
      // -- identification over the interval that just ended --------------------------
      double rp = s[kRate];
      double lam = a0 * std::fabs(rp);
      double rise = -std::expm1(-lam * dt);
      double frac = lam > 0.0 ? rise / lam : dt;
      double sg = rp > 0.0 ? 1.0 : (rp < 0.0 ? -1.0 : 0.0);
      double zh = s[kZhat] + (sg / a0 - s[kZhat]) * rise;  // eq. 4.32
      s[kZhat] = zh;
      double va = s[kV] + (s[kVapp] - s[kV]) * c[kLag];
      s[kVapp] = va;
      double zb = s[kZbar2];
      const double drive[3] = {-zb, -va * zb, std::fabs(rp) * zb};  // eq. 4.40, h = -1
      for (int j = 0; j < 3; ++j) {
        double zj = s[kZeta + j] * (1.0 - rise) + drive[j] * frac;
        s[kZeta + j] = Clip(zj, -2.0 / a0, 2.0 / a0);
      }
      reg[0] = -si, reg[1] = -sdi, reg[2] = 1.0;
      reg[3] = -(zh + s[kZeta]);
      reg[4] = -va * (zh + s[kZeta + 1]);
      reg[5] = std::fabs(rp) * (zh + s[kZeta + 2]);
      reg[6] = -rp, reg[7] = -rp * va;
      double pred = 0.0;
      for (int j = 0; j < ne; ++j) pred += reg[j] * e[j];
      zb = c[kDecay2] * zb + c[kGain2] * (ai - pred);  // prediction error
      s[kZbar2] = zb;
      for (int j = 0; j < ne; ++j) {  // eq. 4.38
        double ej = e[j] + gain[j] * reg[j] * zb;
        e[j] = Clip(ej, lo[i * ne + j], hi[i * ne + j]);
      }
    }
    // -- control at this sample ------------------------------------------------------
    // complementary velocity of the upper end: integrated acceleration above the
    // crossover, stroke rate below it (trapezoidal input over the interval)
    for (int f = 0; f < 2; ++f) {
      double u = f == 0 ? 0.5 * (ai + s[kAprev]) : 0.5 * (sdi + s[kRate]);
      double* qf = qi + f * order;
      for (int j = 0; j < order; ++j) {
        double acc = B[j] * u;
        for (int k = 0; k < order; ++k) acc += A[j * order + k] * qf[k];
        qn[j] = acc;
      }
      for (int j = 0; j < order; ++j) qf[j] = qn[j];
    }
    s[kAprev] = ai;
    const double* q0 = qi;
    const double* q1 = qi + order;
    double low = 0.0, corr = 0.0;
    for (int j = 0; j < order; ++j) {
      low += C[j] * q1[j];
      corr -= C[j] * q0[j];
    }
    for (int j = 0; j < order - 1; ++j) corr += C[j] * q1[j + 1];
    corr += C[order - 1] * (sdi - low);
    double x2 = q0[order - 1] + low;
    double h, hdot;
    FilterRate(si, sdi, c[kEps], c[kK1], m1, c[kM2], &h, &hdot);  // eq. 4.15-4.16
    double z1 = s[kZ1];
    if (!init) {
      z1 += (h * (si - z1) + x2) * (-std::expm1(-h * dt) / h);  // eq. 4.17
      s[kZ1] = z1;
    }
    double lim = (1.0 - c[kMargin]) * m1;
    double zc = Clip(z1, -lim, lim);
    double room = m1 * m1 - zc * zc;
    double z1dot = x2 - h * (z1 - si);
    double alpha = h * (z1 - si) - c[kKappa1] * zc * room;  // eq. 4.21
    double alpha_dot = hdot * (z1 - si) + h * (z1dot - sdi);
    if (std::fabs(z1) < lim) alpha_dot -= c[kKappa1] * (m1 * m1 - 3.0 * zc * zc) * z1dot;
    double z2 = x2 - alpha;  // eq. 4.18
    double model = -e[0] * si - e[1] * sdi + e[2] + corr;
    double force = model - alpha_dot + c[kKappa2] * z2 + c[kMu] * zc / room;  // eq. 4.28
    double zh = s[kZhat];
    double base = (e[3] * (zh + s[kZeta]) + e[6] * sdi -
                   e[5] * std::fabs(sdi) * (zh + s[kZeta + 2]));
    double slope = e[4] * (zh + s[kZeta + 1]) + e[7] * sdi;
    double v;
    bool clipped;
    if (slope != 0.0) {
      double v_raw = (force - base) / slope;  // eq. 4.29
      v = Clip(v_raw, 0.0, c[kVmax]);
      clipped = v != v_raw;
    } else {
      v = 0.0;
      clipped = force != base;
    }
    if (clipped || force * sdi < 0.0) cnt[2 * i + 1] += 1;
    if (std::fabs(si) >= m1) cnt[2 * i] += 1;
    s[kV] = v, s[kRate] = sdi, s[kZ2] = z2, s[kFdes] = force;
    v_out[i] = v;
    // the logged values: estimates, z_hat, z1, z2, force asked (push-apart, N), counts
    double* out = log + i * (ne + 6);
    for (int j = 0; j < ne; ++j) out[j] = e[j];
    out[ne] = s[kZhat], out[ne + 1] = s[kZ1], out[ne + 2] = s[kZ2];
    out[ne + 3] = -s[kFdes] * mass[i];
    out[ne + 4] = static_cast<double>(cnt[2 * i]);
    out[ne + 5] = static_cast<double>(cnt[2 * i + 1]);
  }
  return 0;
}

}  // namespace

// One sample: sizes = (n, ne, order), arrays = the 17 arrays a ... log in the order above,
// their addresses taken once (ctypes converts 3 arguments a call in 0.5 us, 21 in 4 us).
// Returns 0, or -1 if the sizes exceed the kernel's fixed work arrays.
extern "C" __attribute__((visibility("default"))) int monorail_blf_step(
    int init, const int* sizes, void* const* arrays) {
  auto in = [&](int k) { return static_cast<const double*>(arrays[k]); };
  auto out = [&](int k) { return static_cast<double*>(arrays[k]); };
  return BlfStep(init, sizes[0], sizes[1], sizes[2], in(0), in(1), in(2), in(3), out(4), in(5),
                 in(6), in(7), out(8), in(9), in(10), in(11), out(12),
                 static_cast<int64_t*>(arrays[13]), out(14), in(15), out(16));
}
