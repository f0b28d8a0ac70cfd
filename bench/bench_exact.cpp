// Exact KRR and cross-validation (docs/performance.md, "Exact KRR and cross-validation").
// Data: a random 7-DOF robot from the simulator, normalised torques.
#include <benchmark/benchmark.h>

#include <map>

#include "dynkern/core/threads.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/selection/cv.hpp"
#include "dynkern/solvers/exact.hpp"

namespace {

using namespace dynkern;

const Dataset& data_7dof(Index n) {
  static std::map<Index, Dataset> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    SimulationOptions o;
    o.normalize = true;
    it = cache.emplace(n, simulate(random_robot(7, 1), n, 10, StateSampling{}, o).data).first;
  }
  return it->second;
}

// The whole exact fit of 7 joints: features, Gram, factorization, solve.
void BM_Exact_Fit(benchmark::State& state, KernelType type) {
  const Index n = state.range(0);
  set_num_threads(static_cast<int>(state.range(1)));
  const Dataset& d = data_7dof(n);
  KernelParams p;
  p.type = type;
  p.dof = 7;
  p.sigma = type == KernelType::Pol ? 1.0 : 50.0;
  p.sigma_rbfs = 50.0;
  const Kernel kernel(p);
  for (auto _ : state) {
    const PointSet points = kernel.prepare(d.X);
    const Kernel k = kernel.fitted_to(points);
    ExactFit fit = fit_exact(k, points, d.tau, {1e-6});
    benchmark::DoNotOptimize(fit.alpha.data());
  }
  const double nn = static_cast<double>(n);
  state.counters["GFLOP/s"] = benchmark::Counter(nn * nn * nn / 3.0, benchmark::Counter::kIsIterationInvariantRate,
                                                 benchmark::Counter::kIs1000);
  set_num_threads(0);
}

// 3-fold CV over 4 σ × 6 λ (rbfs), the cost that decides model selection.
void BM_Selection_Cv(benchmark::State& state, LambdaPathMethod method) {
  const Index n = state.range(0);
  set_num_threads(static_cast<int>(state.range(1)));
  const Dataset& d = data_7dof(n);
  CvOptions o;
  o.kernel = KernelType::Rbfs;
  o.grid.sigma = {5, 20, 80, 320};
  o.grid.lambda = {1e-8, 1e-6, 1e-4, 1e-3, 1e-2, 1e-1};
  o.lambda_path.method = method;
  int factorizations = 0;
  for (auto _ : state) {
    const CvResult r = cross_validate(d.X, d.tau, o);
    factorizations = r.stats.factorizations;
    benchmark::DoNotOptimize(r.best.data());
  }
  state.counters["factorizations"] = factorizations;
  set_num_threads(0);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Exact_Fit, rbfs, KernelType::Rbfs)
    ->ArgsProduct({{1000, 2000, 5000}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Exact_Fit, pol, KernelType::Pol)
    ->ArgsProduct({{5000}, {2}})
    ->ArgNames({"n", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Selection_Cv, pcg, LambdaPathMethod::Pcg)
    ->ArgsProduct({{2000, 5000}, {2}})
    ->ArgNames({"n", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Selection_Cv, refactor, LambdaPathMethod::Refactor)
    ->ArgsProduct({{2000, 5000}, {2}})
    ->ArgNames({"n", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

BENCHMARK_MAIN();
