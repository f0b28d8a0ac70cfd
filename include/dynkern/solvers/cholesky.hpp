#pragma once
/// \file
/// Dense Cholesky factorization A = L·Lᵀ of symmetric positive definite
/// matrices, the cost that decides exact KRR (K + λI, SPEC "exact solver")
/// and every cross-validation fold, and the triangular solves that use it.
///
/// Speed and the choice of the default backend: docs/performance.md,
/// section "Cholesky factorization".

#include <limits>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/types.hpp"

namespace dynkern {

/// Implementation of `cholesky_in_place`.
enum class CholeskyBackend {
  /// dynkern's tiled factorization (the default): square tiles (128 to 384
  /// rows, by n), right-looking, each tile operation a single-threaded Eigen kernel
  /// run as an OpenMP task; the task dependencies fix the order of every
  /// tile's updates, so L is bitwise identical at every thread count. The
  /// fastest backend measured at n = 1000…5000 on 1 and 2 threads.
  Tiled,
  /// LAPACK's dpotrf (OpenBLAS, its own threads). Not bitwise reproducible
  /// across thread counts; kept as a reference.
  Lapack,
  /// Eigen's blocked LLT, single-threaded; bitwise reproducible.
  Eigen,
};

/// "tiled", "lapack" or "eigen".
const char* to_string(CholeskyBackend backend);

/// Parses "tiled", "lapack" or "eigen"; throws `InvalidArgument` naming the accepted names.
CholeskyBackend parse_cholesky_backend(const char* name);

/// Outcome of `cholesky_in_place`.
struct CholeskyInfo {
  /// `Successful`; `NotPositiveDefinite` when a pivot is ≤ 0; `NumericalIssue`
  /// when a pivot is NaN or ±Inf (the matrix holds non-finite values, or
  /// they arose by overflow).
  Status status = Status::NotComputed;
  /// The first column (0-based) whose pivot failed, or −1.
  Index failed_column = -1;
  /// The failed pivot d_j = a_jj − Σ_{p<j} l_jp², recomputed from the input
  /// diagonal and the computed row j of L (so it may differ from the value the
  /// backend saw by rounding); NaN when nothing failed.
  double pivot = std::numeric_limits<double>::quiet_NaN();

  /// True when `status == Status::Successful`.
  bool ok() const { return status == Status::Successful; }
  /// One English sentence for the user: what failed, where, and what to do
  /// (e.g. increase the regularisation λ).
  std::string message() const;
};

/// Factorizes the lower triangle of the square matrix `a` in place: on
/// success its lower triangle holds L with A = L·Lᵀ. The strict upper
/// triangle is neither read nor written (it may hold anything, NaN included).
/// n³/3 flops. A pivot ≤ 0 gives `NotPositiveDefinite`, a NaN or ±Inf pivot
/// (any non-finite entry of the lower triangle leads to one) gives
/// `NumericalIssue`; `a` is then partially overwritten. Never throws for
/// numerical reasons; throws `InvalidArgument` if `a` is not square.
/// `Tiled` and `Eigen` give bitwise identical results at every thread count.
CholeskyInfo cholesky_in_place(MatrixRef a, CholeskyBackend backend = CholeskyBackend::Tiled);

/// Solves L·Lᵀ·X = B in place (B ← X), L the lower triangle of `l` (n × n),
/// B n × k: a forward then a back substitution by row blocks of L (256 rows
/// for k ≤ 8, else 512) and column chunks of B (256 columns). For k ≤ 8 one
/// thread runs it with a kernel that streams L once (memory-bound: about
/// 8 ms for n = 5000, k = 1); for larger k every block solve and update is an
/// Eigen kernel run as an OpenMP task. 2·n²·k flops; reads L twice.
/// Bitwise identical at every thread count. Reads only the lower triangle of
/// `l`. Throws `InvalidArgument` on mismatched sizes.
void cholesky_solve_in_place(const MatrixCRef& l, MatrixRef b);

/// Solves L·X = B in place (forward substitution), L the lower triangle of
/// `l`. n²·k flops; same blocking and guarantees as `cholesky_solve_in_place`.
void solve_lower_in_place(const MatrixCRef& l, MatrixRef b);

/// Solves Lᵀ·X = B in place (back substitution), L the lower triangle of
/// `l`. n²·k flops; same blocking and guarantees as `cholesky_solve_in_place`.
void solve_lower_transpose_in_place(const MatrixCRef& l, MatrixRef b);

/// Rebuilds a symmetric matrix kept in the strict upper triangle of `a` and
/// in `diagonal`: a(i, j) ← a(j, i) for i > j and a(i, i) ← diagonal(i) + shift.
/// The strict upper triangle is left as it is. With K stored this way, one
/// call before each `cholesky_in_place` factors K + shift·I for several
/// shifts (λ values) without a second copy of K. Parallel over 64 × 64
/// tiles (a cache-blocked transpose), O(n²), bitwise independent of the
/// thread count. Throws `InvalidArgument` if `a` is not square, `diagonal`
/// does not have `a.rows()` entries, or `shift` is not finite.
void restore_lower_from_upper(MatrixRef a, const VectorCRef& diagonal, double shift);

}  // namespace dynkern
