#include "dynkern/solvers/cholesky.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "dynkern/core/threads.hpp"
#include "solvers/blas.hpp"
#include "solvers/cholesky_tiled.hpp"

namespace dynkern {

namespace {

std::string size_text(const MatrixCRef& m) { return std::to_string(m.rows()) + " x " + std::to_string(m.cols()); }

void check_square(const char* parameter, Index rows, Index cols) {
  if (rows != cols) {
    throw_invalid(parameter, "a square matrix", std::to_string(rows) + " x " + std::to_string(cols));
  }
}

void check_solve_sizes(const MatrixCRef& l, const MatrixRef& b) {
  if (l.rows() != l.cols() || b.rows() != l.rows()) {
    throw_invalid("cholesky_solve sizes", "L n x n and B n x k", "L " + size_text(l) + ", B " + size_text(b));
  }
}

}  // namespace

const char* to_string(CholeskyBackend backend) {
  switch (backend) {
    case CholeskyBackend::Tiled: return "tiled";
    case CholeskyBackend::Lapack: return "lapack";
    case CholeskyBackend::Eigen: return "eigen";
  }
  return "unknown";
}

CholeskyBackend parse_cholesky_backend(const char* name) {
  for (auto b : {CholeskyBackend::Tiled, CholeskyBackend::Lapack, CholeskyBackend::Eigen}) {
    if (std::strcmp(name, to_string(b)) == 0) return b;
  }
  throw_invalid("cholesky backend", "one of tiled, lapack, eigen", std::string("'") + name + "'");
}

std::string CholeskyInfo::message() const {
  const std::string where = "the pivot of column " + std::to_string(failed_column) + " is " + format_value(pivot);
  switch (status) {
    case Status::Successful: return "the matrix was factorized";
    case Status::NotComputed: return "the matrix has not been factorized";
    case Status::NotPositiveDefinite:
      return "the matrix is not positive definite: " + where +
             " (it must be > 0); increase the regularisation lambda (the diagonal shift) relative to the "
             "largest diagonal entry";
    case Status::NumericalIssue:
      return "the matrix holds NaN or Inf values: " + where +
             "; check the input data and the kernel parameters for non-finite or overflowing values";
    default: return std::string("the factorization failed: ") + to_string(status) + ", " + where;
  }
}

CholeskyInfo cholesky_in_place(MatrixRef a, CholeskyBackend backend) {
  check_square("cholesky matrix", a.rows(), a.cols());
  CholeskyInfo info;
  const Index n = a.rows();
  const Index lda = a.outerStride();
  // The input diagonal, to report the failed pivot (n doubles: negligible).
  const Vector diagonal = a.diagonal();
  Index failed = -1;
  switch (backend) {
    case CholeskyBackend::Tiled:
      failed = cholesky_detail::factor_tiled(a.data(), n, lda, cholesky_detail::default_factor_tile(n));
      break;
    case CholeskyBackend::Eigen: failed = cholesky_detail::factor_eigen(a.data(), n, lda); break;
    case CholeskyBackend::Lapack: {
      if (n > 0) {
        // dpotrf stops at a pivot <= 0 but carries a NaN pivot on.
        const blas::BlasThreads threads(num_threads());
        const int r = blas::potrf_lower(n, a.data(), lda);
        const Index stop = r > 0 ? r - 1 : n;
        failed = r > 0 ? r - 1 : -1;
        for (Index j = 0; j < stop; ++j) {
          if (!std::isfinite(a(j, j))) {
            failed = j;
            break;
          }
        }
      }
      break;
    }
  }
  if (failed < 0) {
    info.status = Status::Successful;
    return info;
  }
  // Row `failed` of L left of the diagonal is final in every backend when it
  // stops (each computes a column's pivot after the entries it depends on).
  const Index j = failed;
  info.failed_column = j;
  info.pivot = diagonal(j) - a.row(j).head(j).squaredNorm();
  // A NaN or Inf anywhere in row j of the lower triangle reaches pivot j; a
  // pivot recomputed finite from a NaN-free row is still an overflow.
  const bool finite = std::isfinite(info.pivot) && std::isfinite(diagonal(j));
  info.status = finite ? Status::NotPositiveDefinite : Status::NumericalIssue;
  return info;
}

void solve_lower_in_place(const MatrixCRef& l, MatrixRef b) {
  check_solve_sizes(l, b);
  cholesky_detail::solve_lower(l.data(), l.rows(), l.outerStride(), b.data(), b.cols(), b.outerStride(),
                               cholesky_detail::default_solve_blocking(l.rows(), b.cols()));
}

void solve_lower_transpose_in_place(const MatrixCRef& l, MatrixRef b) {
  check_solve_sizes(l, b);
  cholesky_detail::solve_lower_transpose(l.data(), l.rows(), l.outerStride(), b.data(), b.cols(), b.outerStride(),
                                         cholesky_detail::default_solve_blocking(l.rows(), b.cols()));
}

void cholesky_solve_in_place(const MatrixCRef& l, MatrixRef b) {
  check_solve_sizes(l, b);
  const auto blocking = cholesky_detail::default_solve_blocking(l.rows(), b.cols());
  cholesky_detail::solve_lower(l.data(), l.rows(), l.outerStride(), b.data(), b.cols(), b.outerStride(), blocking);
  cholesky_detail::solve_lower_transpose(l.data(), l.rows(), l.outerStride(), b.data(), b.cols(), b.outerStride(),
                                         blocking);
}

void restore_lower_from_upper(MatrixRef a, const VectorCRef& diagonal, double shift) {
  check_square("restore_lower_from_upper matrix", a.rows(), a.cols());
  const Index n = a.rows();
  if (diagonal.size() != n) {
    throw_invalid("restore_lower_from_upper diagonal", std::to_string(n) + " entries",
                  std::to_string(diagonal.size()));
  }
  if (!std::isfinite(shift)) throw_invalid("restore_lower_from_upper shift", "a finite value", format_value(shift));
  constexpr Index kTile = 64;
  const Index t = (n + kTile - 1) / kTile;
  double* p = a.data();
  const Index lda = a.outerStride();
  // One task per tile column of the lower triangle; each tile (I, J), I ≥ J,
  // is read from the upper tile (J, I) while both sit in L1/L2.
#pragma omp parallel for schedule(dynamic, 1) if (n >= 512)
  for (Index tj = 0; tj < t; ++tj) {
    const Index j0 = tj * kTile;
    const Index j1 = std::min(n, j0 + kTile);
    for (Index ti = tj; ti < t; ++ti) {
      const Index i0 = ti * kTile;
      const Index i1 = std::min(n, i0 + kTile);
      for (Index j = j0; j < j1; ++j) {
        for (Index i = std::max(i0, j + 1); i < i1; ++i) p[i + j * lda] = p[j + i * lda];
      }
    }
    for (Index j = j0; j < j1; ++j) p[j + j * lda] = diagonal(j) + shift;
  }
}

}  // namespace dynkern
