#include "solvers/cholesky_tiled.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <exception>
#include <chrono>
#include <utility>

#include "core/progress.hpp"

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

// With a progress hook: the factorization's regions last about this long
// (the hook's interval), the first one this many flops.
constexpr double kStepSeconds = 0.2;
constexpr double kFirstStepFlops = 1e9;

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

// Measured (bench_solvers BM_Solvers_CholeskyTile, docs/performance.md):
// larger tiles run Eigen's kernel closer to its peak, smaller ones keep both
// threads busy near the end of the factorization.
Index default_factor_tile(Index n) {
  if (n < 768) return 128;
  if (n <= 1500) return 256;
  return 384;
}

Index factor_eigen(double* a, Index n, Index lda) {
  if (n <= 0) return -1;
  return factor_diagonal_block(a, n, lda);
}

// One function of ~95 lines: the tasks' `depend` and `default(shared)`
// clauses refer to this frame's variables, which must outlive every task
// (splitting the producer into helpers or lambdas would leave them dangling).
Index factor_tiled(double* a, Index n, Index lda, Index tile) {
  if (n <= 0) return -1;
  tile = std::max<Index>(1, tile);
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
  const auto cube = [](Index m) { return static_cast<double>(m) * static_cast<double>(m) * static_cast<double>(m); };

  // The tasks are created in steps (k, j): j == k, tile column k's diagonal
  // tile and the tiles below it; j > k, its update of tile column j. Without
  // a progress hook all steps run in one parallel region; with one
  // (core/progress.hpp) in regions of about kStepSeconds each, the hook
  // called between them. The dependencies order every tile's updates by
  // their creation, which is the same either way: the same bits.
  const bool steps = detail::progress_active();
  const Index total_steps = t * (t + 1) / 2;
  Index k = 0;
  Index j = 0;
  Index done = 0;
  double budget = kFirstStepFlops;  // flops per region; adapted to the measured rate
  while (k < t) {
    double flops = 0.0;
    const auto started = std::chrono::steady_clock::now();
#pragma omp parallel if (t > 1)
#pragma omp single
    for (; k < t && (!steps || flops < budget); ++done) {
      double* akk = at(k, k);
      const Index nk = size(k);
      if (j == k) {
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
        flops += cube(nk) * (1.0 / 3.0 + static_cast<double>(t - k - 1));
      } else {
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
        flops += cube(nk) * (1.0 + 2.0 * static_cast<double>(t - j - 1));
      }
      if (++j == t) {
        ++k;
        j = k;
      }
    }
    if (!steps || !live()) break;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (seconds > 0.0) budget = std::clamp(flops / seconds * kStepSeconds, kFirstStepFlops, 1e3 * kFirstStepFlops);
    detail::progress_step(done, total_steps);
  }
  trap.rethrow();
  return failed.load();
}

// Measured (BM_Solvers_CholeskySolveBlocks, docs/performance.md): with a
// handful of columns the solve streams L and only the row blocks matter;
// with hundreds, wider chunks and taller blocks run Eigen's kernel faster.
SolveBlocking default_solve_blocking(Index /*n*/, Index k) {
  if (k <= 8) return SolveBlocking{256, 8};
  return SolveBlocking{512, 256};
}

namespace {

// ---- products with few right-hand sides (k ≤ kSmallK) --------------------
// Eigen's general product packs its left operand, a whole pass over the L
// block in memory, which costs more than the product when B has a handful of
// columns. These kernels stream the L block once and keep the k columns in
// registers. Plain loops with fixed trip counts (the compiler vectorizes the
// `omp simd` lane loops); their summation order is fixed by the code.

constexpr Index kSmallK = 8;
#if defined(__AVX512F__)
constexpr int kLanes = 8;
constexpr int kRegisters = 32;
#elif defined(__AVX__)
constexpr int kLanes = 4;
constexpr int kRegisters = 16;
#else
constexpr int kLanes = 2;
constexpr int kRegisters = 16;
#endif

// y (m × K) −= a (m × p) · x (p × K), all column-major.
template <int K>
void small_product(Index m, Index p, const double* a, Index lda, const double* x, Index ldx, double* y, Index ldy) {
  // Rows per register block: K·(R/W) accumulators plus the loads.
  constexpr int kVectors = std::max(1, std::min(8, (kRegisters - 4) / K));
  constexpr int R = kVectors * kLanes;
  Index i0 = 0;
  for (; i0 + R <= m; i0 += R) {
    double acc[K][R] = {};
    for (Index j = 0; j < p; ++j) {
      const double* col = a + i0 + j * lda;
      for (int c = 0; c < K; ++c) {
        const double xc = x[j + c * ldx];
#pragma omp simd
        for (int r = 0; r < R; ++r) acc[c][r] += col[r] * xc;
      }
    }
    for (int c = 0; c < K; ++c) {
#pragma omp simd
      for (int r = 0; r < R; ++r) y[i0 + r + c * ldy] -= acc[c][r];
    }
  }
  for (; i0 < m; ++i0) {
    double acc[K] = {};
    for (Index j = 0; j < p; ++j) {
      for (int c = 0; c < K; ++c) acc[c] += a[i0 + j * lda] * x[j + c * ldx];
    }
    for (int c = 0; c < K; ++c) y[i0 + c * ldy] -= acc[c];
  }
}

// y (m × K) −= aᵀ · x with a p × m: dot products of the columns of a (contiguous)
// with the columns of x, C columns of a at a time, one vector accumulator each.
template <int K>
void small_product_transposed(Index m, Index p, const double* a, Index lda, const double* x, Index ldx, double* y,
                              Index ldy) {
  constexpr int C = std::max(1, std::min(4, (kRegisters - 2 - K) / (K + 1)));
  constexpr int W = kLanes;
  Index i0 = 0;
  for (; i0 + C <= m; i0 += C) {
    double acc[C][K][W] = {};
    Index j = 0;
    for (; j + W <= p; j += W) {
      for (int ii = 0; ii < C; ++ii) {
        const double* col = a + j + (i0 + ii) * lda;
        for (int c = 0; c < K; ++c) {
          const double* xc = x + j + c * ldx;
#pragma omp simd
          for (int v = 0; v < W; ++v) acc[ii][c][v] += col[v] * xc[v];
        }
      }
    }
    for (int ii = 0; ii < C; ++ii) {
      for (int c = 0; c < K; ++c) {
        double s = 0.0;
        for (int v = 0; v < W; ++v) s += acc[ii][c][v];
        for (Index jj = j; jj < p; ++jj) s += a[jj + (i0 + ii) * lda] * x[jj + c * ldx];
        y[i0 + ii + c * ldy] -= s;
      }
    }
  }
  for (; i0 < m; ++i0) {
    for (int c = 0; c < K; ++c) {
      double s = 0.0;
      for (Index jj = 0; jj < p; ++jj) s += a[jj + i0 * lda] * x[jj + c * ldx];
      y[i0 + c * ldy] -= s;
    }
  }
}

using SmallKernel = void (*)(Index, Index, const double*, Index, const double*, Index, double*, Index);

template <bool Transposed, int... Ks>
constexpr std::array<SmallKernel, sizeof...(Ks)> small_kernels(std::integer_sequence<int, Ks...>) {
  if constexpr (Transposed) {
    return {&small_product_transposed<Ks + 1>...};
  } else {
    return {&small_product<Ks + 1>...};
  }
}

// The kernel for k columns (1 ≤ k ≤ kSmallK).
SmallKernel small_kernel(Index k, bool transposed) {
  static constexpr auto plain = small_kernels<false>(std::make_integer_sequence<int, kSmallK>{});
  static constexpr auto trans = small_kernels<true>(std::make_integer_sequence<int, kSmallK>{});
  return (transposed ? trans : plain)[static_cast<std::size_t>(k - 1)];
}


// Shared driver of the two substitutions, on (row block, column chunk)
// blocks of B. Step s solves the diagonal row block j = step(s), then updates
// every block that j feeds (below it going forward, above it going back).
// Each solve and update is an OpenMP task; its dependencies on the blocks of
// B it reads and writes order the updates of every block as they are
// created, so the result does not depend on the schedule. (Tasks rather than
// loops with barriers: on an oversubscribed machine a descheduled thread then
// delays only the tasks that wait for its block.)
template <class Diag, class Update>
void substitute(Index n, Index k, double* b, Index ldb, SolveBlocking blocking, bool forward, Diag&& solve_diag,
                Update&& update) {
  const Index rb = std::max<Index>(1, blocking.rows);
  const Index cb = std::max<Index>(1, blocking.cols);
  const Index t = (n + rb - 1) / rb;
  const Index chunks = (k + cb - 1) / cb;
  const auto rows = [&](Index i) { return std::pair<Index, Index>(i * rb, std::min(rb, n - i * rb)); };
  const auto cols = [&](Index q) { return std::pair<Index, Index>(q * cb, std::min(cb, k - q * cb)); };
  const auto at = [&](Index i, Index q) { return b + i * rb + q * cb * ldb; };
  ErrorTrap trap;
  // With k ≤ kSmallK the solve is bound by the memory traffic of reading L;
  // measured at n = 5000 on the shared 2-core machine (docs/performance.md),
  // one thread took 9.8 ms (k = 1) where two took 29 ms (median), the second
  // thread adding synchronisation and little bandwidth: run alone. Below
  // ~10⁵ flops a parallel region is not worth its few microseconds either.
  const bool parallel = t > 1 && k > kSmallK &&
                        static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(k) > 2.0e5;
#pragma omp parallel if (parallel)
#pragma omp single
  for (Index s = 0; s < t; ++s) {
    const Index j = forward ? s : t - 1 - s;
    for (Index q = 0; q < chunks; ++q) {
      double* bjq = at(j, q);
#pragma omp task default(shared) firstprivate(j, q, bjq) depend(inout : bjq[0])
      trap.run([&] { solve_diag(rows(j), cols(q)); });
    }
    const Index first = forward ? j + 1 : 0;
    const Index last = forward ? t : j;
    for (Index i = first; i < last; ++i) {
      for (Index q = 0; q < chunks; ++q) {
        double* bjq = at(j, q);
        double* biq = at(i, q);
#pragma omp task default(shared) firstprivate(i, j, q, bjq, biq) depend(in : bjq[0]) depend(inout : biq[0])
        trap.run([&] { update(rows(i), rows(j), cols(q)); });
      }
    }
  }
  trap.rethrow();
}

// L·X = B (Transposed = false, forward) or Lᵀ·X = B (true, backward) in place
// of B: one diagonal solve and one update shape, the transposed one reading
// (Lᵀ)_ij = (L_ji)ᵀ, i.e. row block j, column block i of L.
template <bool Transposed>
void solve_triangular(const double* l, Index n, Index ldl, double* b, Index k, Index ldb, SolveBlocking blocking) {
  if (n <= 0 || k <= 0) return;
  using Range = std::pair<Index, Index>;
  substitute(
      n, k, b, ldb, blocking, !Transposed,
      [&](Range r, Range c) {
        const ConstBlock ljj(l + r.first + r.first * ldl, r.second, r.second, Eigen::OuterStride<>(ldl));
        Block bj(b + r.first + c.first * ldb, r.second, c.second, Eigen::OuterStride<>(ldb));
        if constexpr (Transposed) {
          ljj.triangularView<Eigen::Lower>().transpose().solveInPlace(bj);
        } else {
          ljj.triangularView<Eigen::Lower>().solveInPlace(bj);
        }
      },
      [&](Range ri, Range rj, Range c) {
        const Range rows = Transposed ? rj : ri;  // the block of L read: L_ij, or L_ji for Lᵀ
        const Range cols = Transposed ? ri : rj;
        const ConstBlock lb(l + rows.first + cols.first * ldl, rows.second, cols.second, Eigen::OuterStride<>(ldl));
        const ConstBlock bj(b + rj.first + c.first * ldb, rj.second, c.second, Eigen::OuterStride<>(ldb));
        if (c.second <= kSmallK) {
          small_kernel(c.second, Transposed)(ri.second, rj.second, lb.data(), ldl, bj.data(), ldb,
                                             b + ri.first + c.first * ldb, ldb);
          return;
        }
        Block bi(b + ri.first + c.first * ldb, ri.second, c.second, Eigen::OuterStride<>(ldb));
        if constexpr (Transposed) {
          bi.noalias() -= lb.transpose() * bj;
        } else {
          bi.noalias() -= lb * bj;
        }
      });
}

}  // namespace

void solve_lower(const double* l, Index n, Index ldl, double* b, Index k, Index ldb, SolveBlocking blocking) {
  solve_triangular<false>(l, n, ldl, b, k, ldb, blocking);
}

void solve_lower_transpose(const double* l, Index n, Index ldl, double* b, Index k, Index ldb,
                           SolveBlocking blocking) {
  solve_triangular<true>(l, n, ldl, b, k, ldb, blocking);
}

}  // namespace dynkern::cholesky_detail
