#include "solvers/cholesky_tiled.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>

namespace dynkern::cholesky_detail {

namespace {

using Block = Eigen::Map<Matrix, 0, Eigen::OuterStride<>>;
using ConstBlock = Eigen::Map<const Matrix, 0, Eigen::OuterStride<>>;

// Remembers the first exception thrown inside a parallel region (Eigen's
// kernels may throw std::bad_alloc), so that it is rethrown on the calling
// thread instead of terminating the program.
class ErrorTrap {
 public:
  template <class F>
  void run(F&& f) {
    if (failed_.load(std::memory_order_relaxed)) return;
    try {
      f();
    } catch (...) {
#pragma omp critical(dynkern_cholesky_error)
      {
        if (!error_) error_ = std::current_exception();
      }
      failed_.store(true, std::memory_order_relaxed);
    }
  }
  bool failed() const { return failed_.load(std::memory_order_relaxed); }
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
};

// Eigen's blocked LLT of one diagonal tile; the first column whose pivot is
// not positive (Eigen stops there) or not finite (Eigen carries a NaN on), or
// −1. Eigen::internal::llt_inplace is what Eigen::LLT::compute calls; using it
// directly gives the failing column, which LLT::info() does not, and skips
// LLT's extra pass computing the matrix's 1-norm.
Index factor_diagonal_block(double* a, Index n, Index lda) {
  Block m(a, n, n, Eigen::OuterStride<>(lda));
  const Index stop = Eigen::internal::llt_inplace<double, Eigen::Lower>::blocked(m);
  const Index limit = stop >= 0 ? stop : n;
  for (Index j = 0; j < limit; ++j) {
    if (!std::isfinite(m(j, j))) return j;
  }
  return stop;
}

}  // namespace

Index default_factor_tile(Index n) { return n <= 1500 ? 256 : 384; }

Index factor_eigen(double* a, Index n, Index lda) {
  if (n <= 0) return -1;
  return factor_diagonal_block(a, n, lda);
}

Index factor_tiled(double* a, Index n, Index lda, Index tile) {
  if (n <= 0) return -1;
  if (tile >= n) return factor_diagonal_block(a, n, lda);
  const Index t = (n + tile - 1) / tile;
  const auto size = [&](Index i) { return std::min(tile, n - i * tile); };
  const auto at = [&](Index i, Index j) { return a + i * tile + j * tile * lda; };

  // Written once, by the task factoring the diagonal tile that fails; every
  // later diagonal tile depends on that task, so the first failure is the
  // one reported whatever the schedule.
  std::atomic<Index> failed{-1};
  ErrorTrap trap;
  const auto live = [&] { return failed.load(std::memory_order_relaxed) < 0 && !trap.failed(); };

#pragma omp parallel if (t > 1)
#pragma omp single
  for (Index k = 0; k < t; ++k) {
    double* akk = at(k, k);
    const Index nk = size(k);
#pragma omp task default(shared) firstprivate(k, akk, nk) depend(inout : akk[0])
    trap.run([&] {
      if (!live()) return;
      const Index f = factor_diagonal_block(akk, nk, lda);
      if (f >= 0) failed.store(k * tile + f, std::memory_order_relaxed);
    });
    for (Index i = k + 1; i < t; ++i) {
      double* aik = at(i, k);
      const Index ni = size(i);
#pragma omp task default(shared) firstprivate(aik, akk, ni, nk) depend(in : akk[0]) depend(inout : aik[0])
      trap.run([&] {
        if (!live()) return;
        const ConstBlock lkk(akk, nk, nk, Eigen::OuterStride<>(lda));
        Block bik(aik, ni, nk, Eigen::OuterStride<>(lda));
        lkk.triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(bik);
      });
    }
    for (Index j = k + 1; j < t; ++j) {
      double* ajk = at(j, k);
      double* ajj = at(j, j);
      const Index nj = size(j);
#pragma omp task default(shared) firstprivate(ajk, ajj, nj, nk) depend(in : ajk[0]) depend(inout : ajj[0])
      trap.run([&] {
        if (!live()) return;
        const ConstBlock ljk(ajk, nj, nk, Eigen::OuterStride<>(lda));
        Block cjj(ajj, nj, nj, Eigen::OuterStride<>(lda));
        cjj.selfadjointView<Eigen::Lower>().rankUpdate(ljk, -1.0);
      });
      for (Index i = j + 1; i < t; ++i) {
        double* aik = at(i, k);
        double* aij = at(i, j);
        const Index ni = size(i);
#pragma omp task default(shared) firstprivate(aik, ajk, aij, ni, nj, nk) depend(in : aik[0], ajk[0]) \
    depend(inout : aij[0])
        trap.run([&] {
          if (!live()) return;
          const ConstBlock lik(aik, ni, nk, Eigen::OuterStride<>(lda));
          const ConstBlock ljk(ajk, nj, nk, Eigen::OuterStride<>(lda));
          Block cij(aij, ni, nj, Eigen::OuterStride<>(lda));
          cij.noalias() -= lik * ljk.transpose();
        });
      }
    }
  }
  trap.rethrow();
  return failed.load();
}

SolveBlocking default_solve_blocking(Index /*n*/, Index /*k*/) { return SolveBlocking{256, 128}; }

namespace {

// Shared driver of the two substitutions. Step s handles the diagonal row
// block `diag(s)`: its column chunks are solved in parallel, then every
// (row block, column chunk) that it feeds is updated in parallel. A block is
// always updated by one thread, and its updates come in step order.
template <class Diag, class Update>
void substitute(Index n, Index k, SolveBlocking blocking, bool forward, Diag&& solve_diag, Update&& update) {
  const Index rb = std::max<Index>(1, blocking.rows);
  const Index cb = std::max<Index>(1, blocking.cols);
  const Index t = (n + rb - 1) / rb;
  const Index chunks = (k + cb - 1) / cb;
  const auto rows = [&](Index i) { return std::pair<Index, Index>(i * rb, std::min(rb, n - i * rb)); };
  const auto cols = [&](Index q) { return std::pair<Index, Index>(q * cb, std::min(cb, k - q * cb)); };
  ErrorTrap trap;
  // A parallel region costs a few microseconds; below ~10⁵ flops run alone.
  const bool parallel = t > 1 && static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(k) > 2.0e5;
#pragma omp parallel if (parallel)
  for (Index s = 0; s < t; ++s) {
    const Index j = forward ? s : t - 1 - s;
#pragma omp for schedule(dynamic, 1)
    for (Index q = 0; q < chunks; ++q) {
      trap.run([&] { solve_diag(rows(j), cols(q)); });
    }
    // The blocks fed by block j: those below it (forward) or above it (back).
    const Index first = forward ? j + 1 : 0;
    const Index count = forward ? t - j - 1 : j;
#pragma omp for schedule(dynamic, 1)
    for (Index u = 0; u < count * chunks; ++u) {
      trap.run([&] { update(rows(first + u / chunks), rows(j), cols(u % chunks)); });
    }
  }
  trap.rethrow();
}

}  // namespace

void solve_lower(const double* l, Index n, Index ldl, double* b, Index k, Index ldb, SolveBlocking blocking) {
  if (n <= 0 || k <= 0) return;
  using Range = std::pair<Index, Index>;
  substitute(
      n, k, blocking, true,
      [&](Range r, Range c) {
        const ConstBlock ljj(l + r.first + r.first * ldl, r.second, r.second, Eigen::OuterStride<>(ldl));
        Block bj(b + r.first + c.first * ldb, r.second, c.second, Eigen::OuterStride<>(ldb));
        ljj.triangularView<Eigen::Lower>().solveInPlace(bj);
      },
      [&](Range ri, Range rj, Range c) {
        const ConstBlock lij(l + ri.first + rj.first * ldl, ri.second, rj.second, Eigen::OuterStride<>(ldl));
        const ConstBlock bj(b + rj.first + c.first * ldb, rj.second, c.second, Eigen::OuterStride<>(ldb));
        Block bi(b + ri.first + c.first * ldb, ri.second, c.second, Eigen::OuterStride<>(ldb));
        bi.noalias() -= lij * bj;
      });
}

void solve_lower_transpose(const double* l, Index n, Index ldl, double* b, Index k, Index ldb,
                           SolveBlocking blocking) {
  if (n <= 0 || k <= 0) return;
  using Range = std::pair<Index, Index>;
  substitute(
      n, k, blocking, false,
      [&](Range r, Range c) {
        const ConstBlock ljj(l + r.first + r.first * ldl, r.second, r.second, Eigen::OuterStride<>(ldl));
        Block bj(b + r.first + c.first * ldb, r.second, c.second, Eigen::OuterStride<>(ldb));
        ljj.triangularView<Eigen::Lower>().transpose().solveInPlace(bj);
      },
      [&](Range ri, Range rj, Range c) {
        // (Lᵀ)_ij = (L_ji)ᵀ: row block j, column block i of L.
        const ConstBlock lji(l + rj.first + ri.first * ldl, rj.second, ri.second, Eigen::OuterStride<>(ldl));
        const ConstBlock bj(b + rj.first + c.first * ldb, rj.second, c.second, Eigen::OuterStride<>(ldb));
        Block bi(b + ri.first + c.first * ldb, ri.second, c.second, Eigen::OuterStride<>(ldb));
        bi.noalias() -= lji.transpose() * bj;
      });
}

}  // namespace dynkern::cholesky_detail
