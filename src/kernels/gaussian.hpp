#pragma once
// The Gaussian tile body shared by rbf and rbfs (private).

#include "kernels/simd.hpp"

namespace dynkern::detail {

/// exp(−‖a − b‖²·scale) over all `d` features, the squared distance by
/// differences (exact 0 for coincident points, so the diagonal is exactly 1;
/// no cancellation for close points). Symmetric in a and b bit for bit.
struct GaussianBody {
  Index d;
  double neg_scale;  // −1/(2σ)

  template <int C>
  void eval(const double* p, Index ps, const double* b, Index ldb, Vec* r) const {
    Vec acc[C];
    for (int c = 0; c < C; ++c) acc[c] = Vec(0.0);
    add_squared_differences<C>(p, ps, b, ldb, 0, d, acc);
    for (int c = 0; c < C; ++c) r[c] = xsimd::exp(acc[c] * Vec(neg_scale));
  }
};

/// Flops of one Gaussian entry over d features: a subtraction and an FMA per
/// feature, the scaling, and exp counted as 25 (its reduction, degree-5
/// polynomial, division and exponent scaling in xsimd).
inline double gaussian_flops(Index d) { return 3.0 * static_cast<double>(d) + 1.0 + 25.0; }

}  // namespace dynkern::detail
