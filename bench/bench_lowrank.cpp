// Low-rank solvers: Nyström and random-feature fits, centre selection and
// prediction, the symmetric rank update they are bounded by, and OpenBLAS
// dsyrk/dgemm as references (same run).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "dynkern/core/random.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/solvers/centres.hpp"
#include "dynkern/solvers/nystrom.hpp"
#include "dynkern/solvers/random_features.hpp"
#include "solvers/blas.hpp"
#include "solvers/lowrank_detail.hpp"
#include "solvers/products.hpp"

namespace {

using namespace dynkern;

constexpr int kDof = 7;

// i.i.d. states (SPEC §4 ranges) and a smooth torque-like target, seeded.
Dataset make_data(Index n, std::uint64_t seed) {
  Rng rng(seed);
  Dataset d;
  d.dof = kDof;
  d.X.resize(n, 3 * kDof);
  for (Index i = 0; i < n; ++i) {
    for (int j = 0; j < kDof; ++j) {
      d.X(i, j) = rng.uniform(-M_PI, M_PI);
      d.X(i, kDof + j) = rng.uniform(-2, 2);
      d.X(i, 2 * kDof + j) = rng.uniform(-4, 4);
    }
  }
  d.tau = (d.X.leftCols(kDof).array().sin() * d.X.rightCols(kDof).array() + d.X.middleCols(kDof, kDof).array()).matrix();
  return d;
}

const Dataset& data(Index n) {
  static std::map<Index, Dataset> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, make_data(n, 1)).first;
  return it->second;
}

// Third argument: 0 = whitened form (triangular solves + rank update, 2·n·m²
// flops), 1 = normal form (the rank update only, n·m² flops). Pinned, so the
// rate does not depend on what `auto` would pick for these states.
void BM_Lowrank_NystromFit(benchmark::State& state) {
  const Index n = state.range(0), m = state.range(1);
  const bool normal = state.range(2) == 1;
  const Dataset& d = data(n);
  const RbfsKernel kernel(kDof, 4.0);
  const PointSet train = kernel.prepare(d.X);
  NystromOptions o;
  o.rank = m;
  o.formulation = normal ? NystromFormulation::Normal : NystromFormulation::Whitened;
  for (auto _ : state) {
    NystromFit fit = fit_nystrom(kernel, train, d.tau, {1e-3}, o);
    benchmark::DoNotOptimize(fit.alpha.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter((normal ? 1.0 : 2.0) * n * m * m * state.iterations(),
                                                 benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_Lowrank_NystromFit)
    ->Args({20000, 250, 0})
    ->Args({20000, 500, 0})
    ->Args({20000, 1000, 0})
    ->Args({20000, 1000, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Lowrank_RffFit(benchmark::State& state) {
  const Index n = state.range(0), D = state.range(1);
  const Dataset& d = data(n);
  const RbfsKernel kernel(kDof, 4.0);
  RandomFeatureOptions o;
  o.features = D;
  for (auto _ : state) {
    RandomFeatureFit fit = fit_random_features(kernel, d.X, d.tau, {1e-3}, o);
    benchmark::DoNotOptimize(fit.weights.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(1.0 * n * D * D * state.iterations(), benchmark::Counter::kIsRate,
                                                 benchmark::Counter::kIs1000);
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_Lowrank_RffFit)->Args({20000, 500})->Args({20000, 1000})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Lowrank_PivotedCentres(benchmark::State& state) {
  const Index n = state.range(0), m = state.range(1);
  const Dataset& d = data(n);
  const RbfsKernel kernel(kDof, 4.0);
  const PointSet train = kernel.prepare(d.X);
  for (auto _ : state) benchmark::DoNotOptimize(pivoted_cholesky_centres(kernel, train, m, 0).data());
  state.counters["GFLOP/s"] = benchmark::Counter(1.0 * n * m * m * state.iterations(), benchmark::Counter::kIsRate,
                                                 benchmark::Counter::kIs1000);
}
BENCHMARK(BM_Lowrank_PivotedCentres)->Args({20000, 500})->Unit(benchmark::kMillisecond)->UseRealTime();

// Prediction through a fitted model (scaling + kernel expansion / features).
void predict_bench(benchmark::State& state, SolverKind solver) {
  const Index rank = state.range(0), batch = state.range(1);
  static std::map<std::pair<int, Index>, Model> models;
  auto key = std::make_pair(static_cast<int>(solver), rank);
  if (models.find(key) == models.end()) {
    FitOptions o;
    JointSpec spec;
    spec.kernel.type = KernelType::Rbfs;
    spec.kernel.sigma = 4.0;
    spec.lambda = 1e-3;
    o.joints = {spec};
    o.solver = solver;
    o.nystrom.rank = rank;
    o.features.features = rank;
    models.emplace(key, fit_model(data(5000), o).model);
  }
  const Model& model = models.at(key);
  const Matrix X = make_data(batch, 2).X;
  for (auto _ : state) {
    Matrix f = model.predict(X);
    benchmark::DoNotOptimize(f.data());
  }
  // time / (samples·1e-6): microseconds per sample.
  state.counters["us_per_sample"] = benchmark::Counter(1e-6 * static_cast<double>(batch) * state.iterations(),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_Lowrank_PredictNystrom(benchmark::State& state) { predict_bench(state, SolverKind::Nystrom); }
void BM_Lowrank_PredictRff(benchmark::State& state) { predict_bench(state, SolverKind::RandomFeatures); }
BENCHMARK(BM_Lowrank_PredictNystrom)->Args({1000, 1})->Args({1000, 1000})->Args({1000, 10000})->UseRealTime();
BENCHMARK(BM_Lowrank_PredictRff)->Args({1000, 1})->Args({1000, 1000})->Args({1000, 10000})->UseRealTime();

// References: OpenBLAS dsyrk of n × m (what the rank update replaced) and dgemm.
void BM_Lowrank_DsyrkReference(benchmark::State& state) {
  const Index n = state.range(0), m = state.range(1);
  const Matrix Z = Matrix::Random(n, m);
  Matrix G(m, m);
  for (auto _ : state) {
    blas::syrk('L', 'T', m, n, 1.0, Z.data(), n, 0.0, G.data(), m);
    benchmark::DoNotOptimize(G.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(1.0 * n * m * m * state.iterations(), benchmark::Counter::kIsRate,
                                                 benchmark::Counter::kIs1000);
}
BENCHMARK(BM_Lowrank_DsyrkReference)->Args({20000, 1000})->Unit(benchmark::kMillisecond)->UseRealTime();

// What the solvers use instead of dsyrk: Eigen kernels on fixed column panels
// (bitwise reproducible at every thread count), in 16 MiB row blocks as the fit
// streams them.
void BM_Lowrank_GramUpdate(benchmark::State& state) {
  const Index n = state.range(0), m = state.range(1);
  const Index rows = detail::default_block_rows(m);
  const Matrix Z = Matrix::Random(rows, m);
  Matrix G(m, m);
  for (auto _ : state) {
    G.setZero();
    for (Index first = 0; first < n; first += rows) detail::add_gram_tn(G, Z.topRows(std::min(rows, n - first)));
    benchmark::DoNotOptimize(G.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(1.0 * n * m * m * state.iterations(), benchmark::Counter::kIsRate,
                                                 benchmark::Counter::kIs1000);
}
BENCHMARK(BM_Lowrank_GramUpdate)->Args({20000, 1000})->Args({20000, 2000})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Lowrank_DgemmReference(benchmark::State& state) {
  const Index n = state.range(0);
  const Matrix A = Matrix::Random(n, n), B = Matrix::Random(n, n);
  Matrix C(n, n);
  for (auto _ : state) {
    blas::gemm('N', 'N', n, n, n, 1.0, A.data(), n, B.data(), n, 0.0, C.data(), n);
    benchmark::DoNotOptimize(C.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * n * n * n * state.iterations(), benchmark::Counter::kIsRate,
                                                 benchmark::Counter::kIs1000);
}
BENCHMARK(BM_Lowrank_DgemmReference)->Arg(2000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
