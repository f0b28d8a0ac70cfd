#include "dynkern/solvers/cholesky.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "solvers/blas.hpp"

namespace dynkern {

namespace {

using Block = Eigen::Map<Matrix, 0, Eigen::OuterStride<>>;

// Below this size the factorization and the triangular solves run as plain
// single-threaded Eigen code (deterministic); above it they recurse and all
// work goes to dgemm/dsyrk, which OpenBLAS partitions over the output only,
// so results are identical at any thread count.
constexpr Index kBase = 128;
// Rows of a right-hand side solved by one task in the base triangular solve.
constexpr Index kSolveRows = 256;

// X·Lᵀ = B for X (m × k), L lower (k × k); B ← X.
void trsm_right_lower_trans(const double* l, Index ldl, Index k, double* b, Index ldb, Index m) {
  if (k <= kBase) {
    const Eigen::Map<const Matrix, 0, Eigen::OuterStride<>> L(l, k, k, Eigen::OuterStride<>(ldl));
    const Index tasks = (m + kSolveRows - 1) / kSolveRows;
#pragma omp parallel for schedule(static)
    for (Index t = 0; t < tasks; ++t) {
      const Index r0 = t * kSolveRows;
      const Index r = std::min(kSolveRows, m - r0);
      Block B(b + r0, r, k, Eigen::OuterStride<>(ldb));
      L.triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(B);
    }
    return;
  }
  const Index k1 = (k / 2 + 63) / 64 * 64;
  const Index k2 = k - k1;
  trsm_right_lower_trans(l, ldl, k1, b, ldb, m);
  // B2 ← B2 − X1·L21ᵀ
  blas::gemm('N', 'T', m, k2, k1, -1.0, b, ldb, l + k1, ldl, 1.0, b + k1 * ldb, ldb);
  trsm_right_lower_trans(l + k1 + k1 * ldl, ldl, k2, b + k1 * ldb, ldb, m);
}

// Returns the first failing column or −1.
Index cholesky_recursive(double* a, Index n, Index lda) {
  if (n <= kBase) {
    Block A(a, n, n, Eigen::OuterStride<>(lda));
    Eigen::LLT<Eigen::Ref<Matrix, 0, Eigen::OuterStride<>>, Eigen::Lower> llt(A);
    if (llt.info() == Eigen::Success) return -1;
    // Locate the failing pivot for the report (rare path).
    for (Index j = 0; j < n; ++j) {
      if (!(A(j, j) > 0.0) || !std::isfinite(A(j, j))) return j;
    }
    return 0;
  }
  const Index n1 = (n / 2 + 63) / 64 * 64;
  const Index n2 = n - n1;
  if (const Index f = cholesky_recursive(a, n1, lda); f >= 0) return f;
  double* a21 = a + n1;
  double* a22 = a + n1 + n1 * lda;
  trsm_right_lower_trans(a, lda, n1, a21, lda, n2);
  blas::syrk('L', 'N', n2, n1, -1.0, a21, lda, 1.0, a22, lda);
  if (const Index f = cholesky_recursive(a22, n2, lda); f >= 0) return n1 + f;
  return -1;
}

bool finite_lower(const MatrixRef& a) {
  for (Index j = 0; j < a.cols(); ++j) {
    for (Index i = j; i < a.rows(); ++i) {
      if (!std::isfinite(a(i, j))) return false;
    }
  }
  return true;
}

}  // namespace

const char* to_string(CholeskyBackend backend) {
  switch (backend) {
    case CholeskyBackend::Recursive: return "recursive";
    case CholeskyBackend::Lapack: return "lapack";
    case CholeskyBackend::Eigen: return "eigen";
  }
  return "unknown";
}

CholeskyBackend parse_cholesky_backend(const char* name) {
  for (auto b : {CholeskyBackend::Recursive, CholeskyBackend::Lapack, CholeskyBackend::Eigen}) {
    if (std::strcmp(name, to_string(b)) == 0) return b;
  }
  throw_invalid("cholesky backend", "one of recursive, lapack, eigen", std::string("'") + name + "'");
}

CholeskyInfo cholesky_in_place(MatrixRef a, CholeskyBackend backend) {
  if (a.rows() != a.cols()) {
    throw_invalid("cholesky matrix", "a square matrix",
                  std::to_string(a.rows()) + " x " + std::to_string(a.cols()));
  }
  CholeskyInfo info;
  const Index n = a.rows();
  if (n == 0) {
    info.status = Status::Successful;
    return info;
  }
  Index failed = -1;
  switch (backend) {
    case CholeskyBackend::Recursive:
      failed = cholesky_recursive(a.data(), n, a.outerStride());
      break;
    case CholeskyBackend::Lapack: {
      const int r = blas::potrf_lower(n, a.data(), a.outerStride());
      failed = r > 0 ? r - 1 : -1;
      break;
    }
    case CholeskyBackend::Eigen: {
      Eigen::LLT<Eigen::Ref<Matrix>, Eigen::Lower> llt(a);
      if (llt.info() != Eigen::Success) {
        failed = 0;
        for (Index j = 0; j < n; ++j) {
          if (!(a(j, j) > 0.0)) {
            failed = j;
            break;
          }
        }
      }
      break;
    }
  }
  if (failed >= 0) {
    info.status = Status::NotPositiveDefinite;
    info.failed_column = failed;
  } else if (!finite_lower(a)) {
    info.status = Status::NumericalIssue;
  } else {
    info.status = Status::Successful;
  }
  return info;
}

void cholesky_solve_in_place(const MatrixCRef& l, MatrixRef b) {
  if (l.rows() != l.cols() || b.rows() != l.rows()) {
    throw_invalid("cholesky_solve sizes", "L n x n and B n x k",
                  "L " + std::to_string(l.rows()) + " x " + std::to_string(l.cols()) + ", B " +
                      std::to_string(b.rows()) + " x " + std::to_string(b.cols()));
  }
  l.triangularView<Eigen::Lower>().solveInPlace(b);
  l.triangularView<Eigen::Lower>().transpose().solveInPlace(b);
}

}  // namespace dynkern
