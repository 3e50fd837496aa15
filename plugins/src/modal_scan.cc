// The reduced models' modal recursion (monorail_sim/reduced/simulate.py ModalZOH): the
// discrete system's modes z_{k+1} = lambda z_k + c_k, complex as (real, imaginary) pairs,
// compiled with the plugins so that no run pays a JIT compile; called through ctypes.
#define MONORAIL_EXPORT extern "C" __attribute__((visibility("default")))

// In place, for the n modes over N samples: c[j, k] <- z_{k+1} = lambda_j z_k + c[j, k],
// z_0 the initial modal state; lr, li (n) the eigenvalues, zr0, zi0 (n) the initial
// states, cr, ci (n, N) the modal inputs, real and imaginary parts, row-major.
MONORAIL_EXPORT void monorail_modal_scan(int n, long samples, const double* lr,
                                         const double* li, const double* zr0,
                                         const double* zi0, double* cr, double* ci) {
  for (int j = 0; j < n; ++j) {
    double a = lr[j], b = li[j], zr = zr0[j], zi = zi0[j];
    double* r = cr + j * samples;
    double* i = ci + j * samples;
    for (long k = 0; k < samples; ++k) {
      double next_r = a * zr - b * zi + r[k];
      double next_i = a * zi + b * zr + i[k];
      zr = next_r;
      zi = next_i;
      r[k] = zr;
      i[k] = zi;
    }
  }
}
