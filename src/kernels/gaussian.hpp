#pragma once
// The Gaussian tile body shared by rbf and rbfs (private).

#include "kernels/simd.hpp"

namespace dynkern::detail {

/// exp(−‖a − b‖²·scale) over all `d` features, the squared distance by
/// differences (exact 0 for coincident points, so the diagonal is exactly 1;
/// no cancellation for close points). Symmetric in a and b bit for bit. The
/// sum runs as two partial sums (even and odd features) so that two FMA
/// chains per entry hide the FMA latency.
struct GaussianBody {
  Index d;
  double neg_scale;  // −1/(2σ)

  template <int P, int C>
  void eval(const double* p, Index ps, const double* b, Index ldb, Vec* r) const {
    constexpr int M = P * C;
    Vec even[M];
    Vec odd[M];
    for (int k = 0; k < M; ++k) even[k] = odd[k] = Vec(0.0);
    Index f = 0;
    for (; f + 1 < d; f += 2) {
      const double* b0 = b + f * ldb;
      const double* b1 = b0 + ldb;
      for (int pp = 0; pp < P; ++pp) {
        const Vec a0 = load(p + f * ps + pp * kLanes);
        const Vec a1 = load(p + (f + 1) * ps + pp * kLanes);
        for (int c = 0; c < C; ++c) {
          const Vec t0 = a0 - Vec(b0[c]);
          const Vec t1 = a1 - Vec(b1[c]);
          even[pp * C + c] = xsimd::fma(t0, t0, even[pp * C + c]);
          odd[pp * C + c] = xsimd::fma(t1, t1, odd[pp * C + c]);
        }
      }
    }
    if (f < d) add_squared_differences<P, C>(p, ps, b, ldb, f, d, even);
    for (int k = 0; k < M; ++k) r[k] = exp_nonpositive((even[k] + odd[k]) * Vec(neg_scale));
  }
};

/// Flops of one Gaussian entry over d features: a subtraction and an FMA per
/// feature, the scaling, and exp counted as 25 (its reduction, degree-5
/// polynomial, division and exponent scaling in xsimd).
inline double gaussian_flops(Index d) { return 3.0 * static_cast<double>(d) + 1.0 + 25.0; }

}  // namespace dynkern::detail
