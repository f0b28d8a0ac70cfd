#pragma once
/// \file
/// Dense Cholesky factorization A = L·Lᵀ of symmetric positive definite
/// matrices, the cost that decides exact KRR and every cross-validation fold.

#include "dynkern/core/error.hpp"
#include "dynkern/core/types.hpp"

namespace dynkern {

enum class CholeskyBackend {
  /// dynkern's recursive blocked factorization: trailing updates are BLAS-3
  /// calls (dsyrk/dgemm) and the triangular solves are recursive, so nearly
  /// all flops run at the dgemm rate; bitwise identical at every thread count.
  Recursive,
  /// LAPACK's dpotrf (OpenBLAS). Not bitwise reproducible across thread counts.
  Lapack,
  /// Eigen's LLT (single-threaded).
  Eigen,
};

/// "recursive", "lapack" or "eigen".
const char* to_string(CholeskyBackend backend);
/// Parses a backend name; throws `InvalidArgument` naming the accepted names.
CholeskyBackend parse_cholesky_backend(const char* name);

/// Outcome of a factorization.
struct CholeskyInfo {
  Status status = Status::NotComputed;
  /// First column whose pivot was not positive (0-based), or −1.
  Index failed_column = -1;
};

/// Factorizes the lower triangle of the square matrix `a` in place: on
/// success its lower triangle holds L with A = L·Lᵀ. The strict upper
/// triangle is neither read nor written. O(n³/3) flops.
/// A non-positive (or NaN) pivot gives `Status::NotPositiveDefinite`;
/// `a` is then left partially overwritten.
CholeskyInfo cholesky_in_place(MatrixRef a, CholeskyBackend backend = CholeskyBackend::Recursive);

/// Solves L·Lᵀ·X = B in place (B ← X) with L the lower triangle of `l`.
/// O(n²·k) for k right-hand sides; bitwise identical at every thread count.
void cholesky_solve_in_place(const MatrixCRef& l, MatrixRef b);

}  // namespace dynkern
