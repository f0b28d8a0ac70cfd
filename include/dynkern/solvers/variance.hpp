#pragma once
/// \file
/// What a fit keeps for the predictive variance (SPEC §8; docs/uncertainty.md).
///
/// Kernel ridge regression with λ is the posterior mean of a Gaussian process
/// with prior covariance s²·k̃ and noise variance s²·λ, k̃ the kernel the solver
/// works with (exact: k; Nyström: its subset-of-regressors kernel Q, with the
/// exact prior variance at the test point (DTC); random features: zᵀz;
/// sparse + low-rank: Q + S). The same factorizations the fit computes give
/// the posterior variance; the solvers return them in `VarianceFactors` when
/// their `keep_variance` option is set, and always return yᵀ(K̃ + λI)⁻¹y per
/// output, from which s² = yᵀ(K̃ + λI)⁻¹y / n (maximum likelihood given λ).

#include <cstdint>
#include <string>
#include <vector>

#include "dynkern/core/types.hpp"

namespace dynkern {

/// A simplicial sparse Cholesky factor P·A·Pᵀ = L·Lᵀ of an n × n symmetric
/// positive definite A, in compressed columns: column j of L holds the rows
/// row[col_ptr[j] .. col_ptr[j+1]), the diagonal j first (positive), then
/// rows > j ascending. Row i of P·A is row perm[i] of A.
struct SparseFactor {
  Index n = 0;
  std::vector<std::int64_t> perm;     ///< n entries, a permutation of 0 … n − 1
  std::vector<std::int64_t> col_ptr;  ///< n + 1 offsets, col_ptr[0] = 0, non-decreasing
  std::vector<std::int64_t> row;      ///< nnz row indices
  std::vector<double> value;          ///< nnz entries

  /// Stored entries of L.
  Index nnz() const { return static_cast<Index>(row.size()); }
  /// Throws `InvalidArgument` naming `where` unless the arrays have the
  /// structure above (sizes, ranges, a permutation, the diagonal first and
  /// positive, ascending rows, finite values). O(n + nnz).
  void validate(const std::string& where) const;
  /// x ← A⁻¹·x for one vector of n values (two sparse triangular solves,
  /// O(nnz); `work` is n values of scratch). No allocation.
  void solve(double* x, double* work) const noexcept;
  /// ‖L⁻¹·P·x‖² = xᵀA⁻¹x, leaving y = L⁻¹·P·x in `y` (n values). Skips the
  /// columns whose entry is zero, so a sparse x costs only its reach. No allocation.
  double forward_norm2(const double* x, double* y) const noexcept;
  /// x ← Pᵀ·L⁻ᵀ·y (the second half of `solve`; `y` is overwritten). No allocation.
  void backward(double* y, double* x) const noexcept;
};

/// The factors of a fitted part that its predictive variance needs, one set
/// per distinct λ of the part's outputs (in order of first appearance). The
/// meaning of `factors` and `prior` depends on the solver (m is the number of
/// centres, D of features; all triangular factors are lower and m × m, D × D):
///
/// | solver | `prior` | `factors[l]` | `sparse[l]` | v(x)/s² |
/// |---|---|---|---|---|
/// | exact | empty | F with F·Fᵀ = K + λI | — | k(x,x) − ‖F⁻¹k_x‖² |
/// | Nyström (DTC) | L, L·Lᵀ = K_mm + εI | R, R·Rᵀ = G + λI, G = BᵀB, B = K_nm·L⁻ᵀ | — | k(x,x) − ‖b‖² + λ‖R⁻¹b‖², b = L⁻¹k_m(x) |
/// | random features | empty | R, R·Rᵀ = ZᵀZ + λI | — | λ‖R⁻¹z(x)‖² |
/// | sparse + low-rank | L as Nyström | R, R·Rᵀ = I + UᵀA⁻¹U | A = S + λI | see `SparseLowRankPart` |
struct VarianceFactors {
  std::vector<double> lambdas;
  std::vector<Matrix> factors;
  Matrix prior;
  std::vector<SparseFactor> sparse;

  /// True when nothing is stored.
  bool empty() const { return lambdas.empty(); }
  /// The entry of `lambdas` equal to `lambda`, or −1.
  Index find(double lambda) const;
  /// Bytes of the stored values (packed triangles would take about half).
  double bytes() const;
};

/// s² = q / n for the quadratic forms q = yᵀ(K̃ + λI)⁻¹y of a fit on n
/// samples; NaN where q is not finite (λ = 0 with a low-rank kernel: the
/// Gaussian process is degenerate).
std::vector<double> signal_variance(const Vector& target_quadratic, Index samples);

}  // namespace dynkern
