// Benchmarks of the dense Cholesky factorization and solves
// (include/dynkern/solvers/cholesky.hpp), next to OpenBLAS dgemm, LAPACK
// dpotrf/dpotrs and Eigen measured in the same run. Results and the command:
// docs/performance.md, "Cholesky factorization".
//
// Timing: the factorization and the solves work in place, so every iteration
// first copies the prepared matrix (or right-hand side) into a work buffer.
// The copy is outside the measured time: each iteration times the call alone
// with a steady clock and reports it through SetIterationTime (UseManualTime),
// which is PauseTiming/ResumeTiming without their overhead. What the copy
// costs is measured on its own by BM_Solvers_CopyMatrix.
//
// First touch: on the development machine the first write to freshly
// allocated memory costs about 1.15 s per 200 MB (page faults; measured with
// a 200 MB malloc + one write per cache line). Every output buffer is
// therefore written once before its timed loop, and the work buffers' first
// touch falls in the untimed copy.

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <map>

#include "dynkern/core/threads.hpp"
#include "dynkern/solvers/cholesky.hpp"
#include "solvers/blas.hpp"
#include "solvers/cholesky_tiled.hpp"

namespace {

using dynkern::Index;
using dynkern::Matrix;

// SplitMix64 → [-1, 1): fixed data without std:: distributions.
class BenchRng {
 public:
  explicit BenchRng(std::uint64_t seed) : state_(seed) {}
  double uniform() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
  }

 private:
  std::uint64_t state_;
};

// Symmetric, entries in [-1, 1), diagonal n + [-1, 1): SPD by Gershgorin.
// (Cholesky's cost does not depend on the values; O(n²) to build.)
const Matrix& spd_matrix(Index n) {
  static std::map<Index, Matrix> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Matrix a(n, n);
  BenchRng rng(static_cast<std::uint64_t>(n));
  for (Index j = 0; j < n; ++j) {
    for (Index i = j; i < n; ++i) a(i, j) = a(j, i) = rng.uniform();
    a(j, j) += static_cast<double>(n);
  }
  return cache.emplace(n, std::move(a)).first->second;
}

const Matrix& cholesky_factor(Index n) {
  static std::map<Index, Matrix> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Matrix l = spd_matrix(n);
  dynkern::cholesky_in_place(l);
  return cache.emplace(n, std::move(l)).first->second;
}

Matrix random_matrix(Index rows, Index cols, std::uint64_t seed) {
  Matrix m(rows, cols);
  BenchRng rng(seed);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = rng.uniform();
  return m;
}

template <class F>
double seconds(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double cube(Index n) { return static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(n); }

benchmark::Counter gflops(double flops_per_iteration) {
  return benchmark::Counter(flops_per_iteration * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// ---- factorization ------------------------------------------------------------

// Args: n, threads. n³/3 flops.
void BM_Solvers_Cholesky(benchmark::State& state, dynkern::CholeskyBackend backend) {
  const Index n = state.range(0);
  dynkern::set_num_threads(static_cast<int>(state.range(1)));
  const Matrix& a = spd_matrix(n);
  Matrix work(n, n);
  for (auto _ : state) {
    work = a;
    dynkern::CholeskyInfo info;
    state.SetIterationTime(seconds([&] { info = dynkern::cholesky_in_place(work, backend); }));
    if (!info.ok()) state.SkipWithError(info.message().c_str());
    benchmark::DoNotOptimize(work.data());
  }
  state.counters["GFLOP/s"] = gflops(cube(n) / 3.0);
}

// The tiled factorization at an explicit tile size (tuning of
// cholesky_detail::default_factor_tile). Args: n, tile, threads.
void BM_Solvers_CholeskyTile(benchmark::State& state) {
  const Index n = state.range(0);
  const Index tile = state.range(1);
  dynkern::set_num_threads(static_cast<int>(state.range(2)));
  const Matrix& a = spd_matrix(n);
  Matrix work(n, n);
  for (auto _ : state) {
    work = a;
    Index failed = 0;
    state.SetIterationTime(
        seconds([&] { failed = dynkern::cholesky_detail::factor_tiled(work.data(), n, n, tile); }));
    if (failed >= 0) state.SkipWithError("not positive definite");
    benchmark::DoNotOptimize(work.data());
  }
  state.counters["GFLOP/s"] = gflops(cube(n) / 3.0);
}

// Reference: OpenBLAS C = A·Bᵀ, 2n³ flops. Args: n, threads.
void BM_Solvers_Dgemm(benchmark::State& state) {
  const Index n = state.range(0);
  dynkern::set_num_threads(static_cast<int>(state.range(1)));
  const Matrix a = random_matrix(n, n, 1);
  const Matrix b = random_matrix(n, n, 2);
  Matrix c = Matrix::Zero(n, n);  // first touch outside the timing (see the top)
  for (auto _ : state) {
    dynkern::blas::gemm('N', 'T', n, n, n, 1.0, a.data(), n, b.data(), n, 0.0, c.data(), n);
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/s"] = gflops(2.0 * cube(n));
}

// Reference: Eigen's single-threaded C = A·Bᵀ (the kernel of the tiled
// backend), 2n³ flops. Arg: n.
void BM_Solvers_EigenGemm(benchmark::State& state) {
  const Index n = state.range(0);
  const Matrix a = random_matrix(n, n, 1);
  const Matrix b = random_matrix(n, n, 2);
  Matrix c = Matrix::Zero(n, n);
  for (auto _ : state) {
    c.noalias() = a * b.transpose();
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/s"] = gflops(2.0 * cube(n));
}

// What the untimed copy of each factorization iteration costs (into a buffer
// already touched). Arg: n.
void BM_Solvers_CopyMatrix(benchmark::State& state) {
  const Index n = state.range(0);
  const Matrix& a = spd_matrix(n);
  Matrix work = Matrix::Zero(n, n);
  for (auto _ : state) {
    work = a;
    benchmark::DoNotOptimize(work.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * 2 * n * n * static_cast<std::int64_t>(sizeof(double)));
}

// ---- solves (n = 5000 unless stated) ------------------------------------------

enum class SolveImpl { Dynkern, Eigen, Lapack };

// Args: n, k, threads. 2n²k flops.
void BM_Solvers_CholeskySolve(benchmark::State& state, SolveImpl impl) {
  const Index n = state.range(0);
  const Index k = state.range(1);
  dynkern::set_num_threads(static_cast<int>(state.range(2)));
  const Matrix& l = cholesky_factor(n);
  const Matrix b = random_matrix(n, k, 3);
  Matrix x(n, k);
  for (auto _ : state) {
    x = b;
    state.SetIterationTime(seconds([&] {
      switch (impl) {
        case SolveImpl::Dynkern: dynkern::cholesky_solve_in_place(l, x); break;
        case SolveImpl::Eigen:
          l.triangularView<Eigen::Lower>().solveInPlace(x);
          l.triangularView<Eigen::Lower>().transpose().solveInPlace(x);
          break;
        case SolveImpl::Lapack: dynkern::blas::potrs_lower(n, k, l.data(), n, x.data(), n); break;
      }
    }));
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["GFLOP/s"] = gflops(2.0 * static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(k));
}

// The blocked solve at explicit block sizes (tuning of
// cholesky_detail::default_solve_blocking). Args: n, k, rows, cols, threads.
void BM_Solvers_CholeskySolveBlocks(benchmark::State& state) {
  const Index n = state.range(0);
  const Index k = state.range(1);
  const dynkern::cholesky_detail::SolveBlocking blocking{state.range(2), state.range(3)};
  dynkern::set_num_threads(static_cast<int>(state.range(4)));
  const Matrix& l = cholesky_factor(n);
  const Matrix b = random_matrix(n, k, 3);
  Matrix x(n, k);
  for (auto _ : state) {
    x = b;
    state.SetIterationTime(seconds([&] {
      dynkern::cholesky_detail::solve_lower(l.data(), n, n, x.data(), k, n, blocking);
      dynkern::cholesky_detail::solve_lower_transpose(l.data(), n, n, x.data(), k, n, blocking);
    }));
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["GFLOP/s"] = gflops(2.0 * static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(k));
}

// restore_lower_from_upper: reads the upper and writes the lower triangle.
// Args: n, threads.
void BM_Solvers_RestoreLower(benchmark::State& state) {
  const Index n = state.range(0);
  dynkern::set_num_threads(static_cast<int>(state.range(1)));
  Matrix a = spd_matrix(n);
  const dynkern::Vector d = a.diagonal();
  for (auto _ : state) {
    dynkern::restore_lower_from_upper(a, d, 1e-3);
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * n * (n - 1) * static_cast<std::int64_t>(sizeof(double)));
}

const std::vector<std::int64_t> kSizes = {1000, 2000, 3333, 5000};
const std::vector<std::int64_t> kThreads = {1, 2};

// Each run starts with a warm-up: OpenBLAS's and OpenMP's idle threads keep
// spinning for a while after the previous benchmark and would slow the first
// iterations of the next one.
constexpr double kWarmUp = 0.3;

// The settings of every factorization and solve benchmark: each iteration
// times the call alone, without the copy of its input (manual time, above),
// after a warm-up, in milliseconds.
void factorization_settings(benchmark::internal::Benchmark* b) {
  b->UseManualTime()->MinWarmUpTime(kWarmUp)->Unit(benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_Solvers_Cholesky, tiled, dynkern::CholeskyBackend::Tiled)
    ->ArgsProduct({kSizes, kThreads})
    ->ArgNames({"n", "threads"})
    ->Apply(factorization_settings);
BENCHMARK_CAPTURE(BM_Solvers_Cholesky, lapack, dynkern::CholeskyBackend::Lapack)
    ->ArgsProduct({kSizes, kThreads})
    ->ArgNames({"n", "threads"})
    ->Apply(factorization_settings);
BENCHMARK_CAPTURE(BM_Solvers_Cholesky, eigen, dynkern::CholeskyBackend::Eigen)
    ->ArgsProduct({kSizes, {1}})
    ->ArgNames({"n", "threads"})
    ->Apply(factorization_settings);
BENCHMARK(BM_Solvers_Dgemm)
    ->ArgsProduct({kSizes, kThreads})
    ->ArgNames({"n", "threads"})
    ->UseRealTime()
    ->MinWarmUpTime(kWarmUp)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Solvers_EigenGemm)->ArgsProduct({{1000, 2000, 3333}})->ArgNames({"n"})->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Solvers_CopyMatrix)->ArgsProduct({kSizes})->ArgNames({"n"})->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Solvers_CholeskyTile)
    ->ArgsProduct({{1000, 2000, 5000}, {128, 192, 256, 320, 384, 512}, {2}})
    ->ArgNames({"n", "tile", "threads"})
    ->Apply(factorization_settings);

BENCHMARK_CAPTURE(BM_Solvers_CholeskySolve, dynkern, SolveImpl::Dynkern)
    ->ArgsProduct({{5000}, {1, 7, 64, 1667}, kThreads})
    ->ArgNames({"n", "k", "threads"})
    ->Apply(factorization_settings);
BENCHMARK_CAPTURE(BM_Solvers_CholeskySolve, eigen, SolveImpl::Eigen)
    ->ArgsProduct({{5000}, {1, 7, 64, 1667}, {1}})
    ->ArgNames({"n", "k", "threads"})
    ->Apply(factorization_settings);
BENCHMARK_CAPTURE(BM_Solvers_CholeskySolve, lapack, SolveImpl::Lapack)
    ->ArgsProduct({{5000}, {1, 7, 64, 1667}, kThreads})
    ->ArgNames({"n", "k", "threads"})
    ->Apply(factorization_settings);
BENCHMARK(BM_Solvers_CholeskySolveBlocks)
    ->ArgsProduct({{5000}, {1, 7}, {128, 256, 512}, {8}, {2}})
    ->ArgsProduct({{5000}, {64, 1667}, {256, 512}, {64, 128, 256}, {2}})
    ->ArgNames({"n", "k", "rows", "cols", "threads"})
    ->Apply(factorization_settings);
BENCHMARK(BM_Solvers_RestoreLower)
    ->ArgsProduct({{5000}, kThreads})
    ->ArgNames({"n", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
