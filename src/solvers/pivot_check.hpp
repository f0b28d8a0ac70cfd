#pragma once
// "Numerically positive definite": a Cholesky factorization that completes
// can still have pivots at rounding-noise level (duplicate samples with
// λ = 0); solving with them gives meaningless huge coefficients. The pivot
// of an exactly singular direction comes out at O(√n·ε) relative to the
// diagonal, so a pivot L_jj² ≤ 4·√n·ε·A_jj is treated as a failure; a
// genuine ridge λ ≥ 1e-10 on a diagonal of O(100) stays 20× above that at
// n = 5000.

#include <cmath>
#include <limits>

#include "dynkern/core/types.hpp"

namespace dynkern::detail {

/// The first column whose pivot is at rounding level relative to the
/// matrix diagonal `a_diag` before factorization, or −1.
inline Index negligible_pivot(const MatrixCRef& l, const VectorCRef& a_diag) {
  const Index n = l.rows();
  const double tol = 4.0 * std::sqrt(static_cast<double>(n)) * std::numeric_limits<double>::epsilon();
  for (Index j = 0; j < n; ++j) {
    const double p = l(j, j) * l(j, j);
    if (!(p > tol * std::abs(a_diag[j]))) return j;
  }
  return -1;
}

}  // namespace dynkern::detail
