// Sparse + low-rank solver: the neighbour search, CHOLMOD's numeric
// factorization of S + λI and its solves, and the whole fit, on 7-DOF
// trajectory states (the simulator's trajectory mode), next to references
// measured in the same run: a brute-force pair scan, and OpenBLAS's dense
// Cholesky (dpotrf) and triangular solves at one thread (CHOLMOD runs at one
// OpenBLAS thread, solvers/sparse_cholesky.hpp).
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>

#include "dynkern/robot/sampling.hpp"
#include "dynkern/solvers/cholesky.hpp"
#include "dynkern/solvers/centres.hpp"
#include "dynkern/solvers/neighbours.hpp"
#include "dynkern/solvers/sparse_lowrank.hpp"
#include "solvers/sparse_cholesky.hpp"
#include "solvers/sparse_lowrank_detail.hpp"

namespace {

using namespace dynkern;

constexpr int kDof = 7;
constexpr double kSigma = 4.0;

// Trajectory states (4 trajectories, 100 Hz, SPEC §4 ranges) and a smooth target, seeded.
struct Data {
  Matrix X, Y;
};
const Data& data(Index n) {
  static std::map<Index, Data> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  StateSampling s;
  s.mode = SamplingMode::Trajectory;
  s.trajectory.count = 4;
  const StateSampler sampler(kDof, 1, s);
  Data d;
  d.X.resize(n, 3 * kDof);
  double q[kDof], qd[kDof], qdd[kDof];
  for (Index i = 0; i < n; ++i) {
    sampler.sample(i, q, qd, qdd);
    for (int j = 0; j < kDof; ++j) {
      d.X(i, j) = q[j];
      d.X(i, kDof + j) = qd[j];
      d.X(i, 2 * kDof + j) = qdd[j];
    }
  }
  d.Y = (d.X.leftCols(kDof).array().sin() * d.X.rightCols(kDof).array() + d.X.middleCols(kDof, kDof).array()).matrix();
  return cache.emplace(n, std::move(d)).first->second;
}

const RbfsKernel& kernel() {
  static const RbfsKernel k(kDof, kSigma);
  return k;
}

// Radii of the cases (in the rbfs input map of 28 features).
double radius_of(std::int64_t arg) { return 0.1 * static_cast<double>(arg); }

// state.range(0) = n, range(1) = 10·radius, range(2) = 0 tree / 1 scan.
void BM_Sparse_Pairs(benchmark::State& state) {
  const Index n = state.range(0);
  const double r = radius_of(state.range(1));
  const PointSet p = kernel().prepare(data(n).X);
  const RadiusNeighbours index(p);
  const NeighbourStrategy s = state.range(2) == 0 ? NeighbourStrategy::Tree : NeighbourStrategy::Scan;
  std::size_t pairs = 0;
  for (auto _ : state) {
    const RadiusPairs rp = index.pairs(r, s);
    pairs = rp.row.size();
    benchmark::DoNotOptimize(rp.row.data());
  }
  state.counters["nnz"] = static_cast<double>(pairs);
  state.counters["neighbours"] = (2.0 * static_cast<double>(pairs) - static_cast<double>(n)) / static_cast<double>(n);
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_Sparse_Pairs)
    ->Args({20000, 5, 0})->Args({20000, 5, 1})->Args({20000, 10, 0})->Args({20000, 10, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// The reference: every pair by a naive loop over i < j (n²/2 distances).
void BM_Sparse_PairsNaiveReference(benchmark::State& state) {
  const Index n = state.range(0);
  const double r2 = std::pow(radius_of(state.range(1)), 2);
  const PointSet p = kernel().prepare(data(n).X);
  const Matrix pt = p.features.transpose();
  for (auto _ : state) {
    std::size_t count = 0;
    for (Index j = 0; j < n; ++j) {
      for (Index i = 0; i <= j; ++i) count += (pt.col(i) - pt.col(j)).squaredNorm() < r2 ? 1 : 0;
    }
    benchmark::DoNotOptimize(count);
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_Sparse_PairsNaiveReference)->Args({20000, 5})->Unit(benchmark::kMillisecond)->UseRealTime();

struct Factored {
  detail::SparseSymmetric s;
  std::unique_ptr<detail::SparseCholesky> chol;
};
const Factored& factored(Index n, std::int64_t r10, Index m) {
  static std::map<std::tuple<Index, std::int64_t, Index>, Factored> cache;
  const auto key = std::make_tuple(n, r10, m);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Factored f;
  const SparseLowRankOptions o;
  const PointSet p = kernel().prepare(data(n).X);
  f.s = detail::tapered_residual(kernel(), p, uniform_centres(n, m, 1), radius_of(r10), o);
  f.chol = std::make_unique<detail::SparseCholesky>();
  f.chol->analyse(f.s, SparseFactorization::Auto, nullptr, nullptr);
  f.chol->factorize(f.s, 1e-3, nullptr);
  return cache.emplace(key, std::move(f)).first->second;
}

// Numeric factorization of S + λI with the analysis reused (as for each λ of CV).
// range: n, 10·radius; m = 200 centres.
void BM_Sparse_Factorize(benchmark::State& state) {
  const Factored& f = factored(state.range(0), state.range(1), 200);
  for (auto _ : state) {
    const Status st = f.chol->factorize(f.s, 1e-3, nullptr);
    benchmark::DoNotOptimize(st);
  }
  state.counters["nnz_S"] = static_cast<double>(f.s.nnz());
  state.counters["nnz_L"] = f.chol->factor_nnz();
  state.counters["GFLOP/s"] = benchmark::Counter(f.chol->factor_flops() * static_cast<double>(state.iterations()),
                                                 benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
  state.counters["supernodal"] = f.chol->supernodal() ? 1 : 0;
}
BENCHMARK(BM_Sparse_Factorize)
    ->Args({20000, 5})->Args({20000, 10})->Args({20000, 27})->Args({50000, 5})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// Symbolic analysis (ordering, elimination tree, column counts).
void BM_Sparse_Analyse(benchmark::State& state) {
  const Factored& f = factored(state.range(0), state.range(1), 200);
  for (auto _ : state) {
    detail::SparseCholesky c;
    benchmark::DoNotOptimize(c.analyse(f.s, SparseFactorization::Auto, nullptr, nullptr));
  }
}
BENCHMARK(BM_Sparse_Analyse)->Args({20000, 5})->Args({20000, 10})->Args({20000, 27})->Unit(benchmark::kMillisecond)->UseRealTime();

// Solves with the factor: range(2) right-hand sides (7 = one per joint,
// 208 = the Woodbury basis of m = 200 plus 7 targets, blocks of 16).
void BM_Sparse_Solve(benchmark::State& state) {
  const Factored& f = factored(state.range(0), state.range(1), 200);
  const Index k = state.range(2);
  const Matrix b = Matrix::Ones(f.s.n, k);
  Matrix x;
  for (auto _ : state) {
    x = b;
    f.chol->solve_in_place(x);
    benchmark::DoNotOptimize(x.data());
  }
  // Forward + backward substitution: 4·nnz(L) flops per column.
  state.counters["GFLOP/s"] = benchmark::Counter(4.0 * f.chol->factor_nnz() * static_cast<double>(k * state.iterations()),
                                                 benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_Sparse_Solve)->Args({20000, 5, 7})->Args({20000, 5, 208})->Args({20000, 10, 7})->Args({20000, 27, 7})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole fit: centres, U, neighbours, S, analysis, factorization, Woodbury.
// range: n, 10·radius, m.
void BM_Sparse_Fit(benchmark::State& state) {
  const Index n = state.range(0);
  const Data& d = data(n);
  const PointSet p = kernel().prepare(d.X);
  SparseLowRankOptions o;
  o.rank = state.range(2);
  const double radius = radius_of(state.range(1));
  SparseLowRankStats st;
  for (auto _ : state) {
    SparseLowRankFit fit = fit_sparse_lowrank(kernel(), p, d.Y, {1e-3}, radius, o);
    st = fit.stats;
    benchmark::DoNotOptimize(fit.alpha.data());
  }
  state.counters["nnz_S"] = static_cast<double>(st.nnz);
  state.counters["fill"] = st.fill;
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_Sparse_Fit)->Args({20000, 5, 200})->Args({20000, 10, 200})->Unit(benchmark::kMillisecond)->UseRealTime();

// References: OpenBLAS's dense Cholesky and a 7-column solve with it, at one
// thread like CHOLMOD's BLAS calls.
void BM_Sparse_DenseCholeskyReference(benchmark::State& state) {
  const Index n = state.range(0);
  Matrix a = Matrix::Random(n, n);
  a = a * a.transpose() / static_cast<double>(n);
  a.diagonal().array() += 1.0;
  Matrix l;
  const detail::SingleThreadedBlas one_thread;
  for (auto _ : state) {
    l = a;
    benchmark::DoNotOptimize(cholesky_in_place(l, CholeskyBackend::Lapack));
  }
  state.counters["GFLOP/s"] = benchmark::Counter(std::pow(static_cast<double>(n), 3) / 3.0 * state.iterations(),
                                                 benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_Sparse_DenseCholeskyReference)->Arg(4000)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Sparse_DenseSolveReference(benchmark::State& state) {
  const Index n = state.range(0);
  Matrix l = Matrix::Random(n, n);
  l = l * l.transpose() / static_cast<double>(n);
  l.diagonal().array() += 1.0;
  cholesky_in_place(l, CholeskyBackend::Lapack);
  const Matrix b = Matrix::Ones(n, 7);
  Matrix x;
  const detail::SingleThreadedBlas one_thread;
  for (auto _ : state) {
    x = b;
    cholesky_solve_in_place(l, x);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * static_cast<double>(n) * n * 7 * state.iterations(),
                                                 benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_Sparse_DenseSolveReference)->Arg(4000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
