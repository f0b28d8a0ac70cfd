// Kernel matrices: the tile engine's symmetric Gram, K·V, single-row
// evaluation and tuning sweeps, with references measured in the same run
// (OpenBLAS dgemm, the dot-product form of rbf, a naive scalar loop).
// Results and commands: docs/performance.md, "Kernel matrices".

#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dynkern/core/threads.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/tiles/gram.hpp"

#include "bench_states.hpp"
#include "kernels/simd.hpp"
#include "solvers/blas.hpp"

namespace {

using dynkern::Index;
using dynkern::Kernel;
using dynkern::Matrix;
using dynkern::PointSet;

constexpr int kDof = 7;

// n robot states (bench_states.hpp).
Matrix states(Index n, std::uint64_t seed) { return dynkern::bench::random_states(n, kDof, seed); }

const char* kNames[] = {"pol", "rbf", "rbfs", "mkl"};

// The benchmarked kernels (N = 7); mkl's trace scale fitted on `train`.
Kernel make_kernel(int which, const Matrix& train) {
  switch (which) {
    case 0: return dynkern::PolKernel(kDof, 1.0);
    case 1: return dynkern::RbfKernel(kDof, 3.0);
    case 2: return dynkern::RbfsKernel(kDof, 3.0);
    default: {
      const dynkern::MklKernel mkl(kDof, 1.0, 3.0, 0.5);
      return mkl.with_trace_scale_of(mkl.prepare(train));
    }
  }
}

void set_counters(benchmark::State& state, double entries, double flops) {
  state.counters["entries/s"] = benchmark::Counter(entries, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["FLOP/s"] = benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate);
}

// ---- the symmetric Gram K(X, X) ---------------------------------------------

// Output allocated and touched once, outside the timed loop: the kernel work
// and the mirroring only (BM_Kernels_GramAlloc includes the allocation).
void BM_Kernels_Gram(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Index n = state.range(1);
  dynkern::set_num_threads(static_cast<int>(state.range(2)));
  const Matrix X = states(n, 1);
  const Kernel k = make_kernel(which, X);
  const PointSet x = k.prepare(X);
  Matrix K = Matrix::Zero(n, n);
  for (auto _ : state) {
    dynkern::gram_symmetric_into(k, x, K);
    benchmark::DoNotOptimize(K.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(kNames[which]);
  const double computed = 0.5 * static_cast<double>(n) * static_cast<double>(n + 1);
  set_counters(state, static_cast<double>(n) * static_cast<double>(n), computed * k.flops_per_entry());
  dynkern::set_num_threads(0);
}
BENCHMARK(BM_Kernels_Gram)
    ->ArgNames({"kernel", "n", "threads"})
    ->ArgsProduct({{0, 1, 2, 3}, {1000, 2000, 5000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// gram_symmetric returning a fresh matrix (allocation and first-touch page faults included).
void BM_Kernels_GramAlloc(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Index n = state.range(1);
  dynkern::set_num_threads(static_cast<int>(state.range(2)));
  const Matrix X = states(n, 1);
  const Kernel k = make_kernel(which, X);
  const PointSet x = k.prepare(X);
  for (auto _ : state) {
    Matrix K = dynkern::gram_symmetric(k, x);
    benchmark::DoNotOptimize(K.data());
  }
  state.SetLabel(kNames[which]);
  set_counters(state, static_cast<double>(n) * static_cast<double>(n),
               0.5 * static_cast<double>(n) * static_cast<double>(n + 1) * k.flops_per_entry());
  dynkern::set_num_threads(0);
}
BENCHMARK(BM_Kernels_GramAlloc)
    ->ArgNames({"kernel", "n", "threads"})
    ->ArgsProduct({{0, 1, 2, 3}, {5000}, {2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Tile size sweep (n = 5000, 2 threads).
void BM_Kernels_TileSize(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Index n = 5000;
  dynkern::TileOptions options;
  options.tile_size = state.range(1);
  dynkern::set_num_threads(2);
  const Matrix X = states(n, 1);
  const Kernel k = make_kernel(which, X);
  const PointSet x = k.prepare(X);
  Matrix K = Matrix::Zero(n, n);
  for (auto _ : state) {
    dynkern::gram_symmetric_into(k, x, K, true, options);
    benchmark::DoNotOptimize(K.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(kNames[which]);
  set_counters(state, static_cast<double>(n) * n, 0.5 * static_cast<double>(n) * (n + 1) * k.flops_per_entry());
  dynkern::set_num_threads(0);
}
BENCHMARK(BM_Kernels_TileSize)
    ->ArgNames({"kernel", "tile"})
    ->ArgsProduct({{0, 2}, {16, 32, 64, 128, 256, 512}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Small Gram matrices: where the OpenMP team stops paying for itself
// (n ≤ 512 runs serially at any thread count, n ≥ 724 in parallel).
void BM_Kernels_GramSmall(benchmark::State& state) {
  const Index n = state.range(0);
  dynkern::set_num_threads(static_cast<int>(state.range(1)));
  const Matrix X = states(n, 1);
  const Kernel k = make_kernel(2, X);
  const PointSet x = k.prepare(X);
  Matrix K = Matrix::Zero(n, n);
  dynkern::TileOptions options;
  options.tile_size = 64;
  for (auto _ : state) {
    dynkern::gram_symmetric_into(k, x, K, true, options);
    benchmark::DoNotOptimize(K.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel("rbfs tile 64");
  set_counters(state, static_cast<double>(n) * n, 0.5 * static_cast<double>(n) * (n + 1) * k.flops_per_entry());
  dynkern::set_num_threads(0);
}
BENCHMARK(BM_Kernels_GramSmall)
    ->ArgNames({"n", "threads"})
    ->ArgsProduct({{64, 128, 256, 512, 724, 1024}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

// Cost of waking a 2-thread OpenMP team for an empty parallel loop.
void BM_Kernels_OmpOverhead(benchmark::State& state) {
  omp_set_num_threads(2);
  double sink = 0.0;
  for (auto _ : state) {
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : sink)
    for (int q = 0; q < 2; ++q) sink += q;
    benchmark::DoNotOptimize(sink);
  }
  dynkern::set_num_threads(0);
}
BENCHMARK(BM_Kernels_OmpOverhead)->UseRealTime()->Unit(benchmark::kMicrosecond);

// ---- K(X, Y)·V without storing K, and the one-sample path -----------------------

void BM_Kernels_GramTimes(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Index n = 5000;
  dynkern::set_num_threads(static_cast<int>(state.range(1)));
  const Matrix X = states(n, 1);
  const Matrix Y = states(n, 2);
  const Kernel k = make_kernel(which, Y);
  const PointSet x = k.prepare(X);
  const PointSet y = k.prepare(Y);
  const Matrix V = states(n, 3).leftCols(kDof);
  Matrix out(n, kDof);
  for (auto _ : state) {
    dynkern::gram_times_into(k, x, y, V, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(kNames[which]);
  const double entries = static_cast<double>(n) * n;
  set_counters(state, entries, entries * (k.flops_per_entry() + 2.0 * kDof));
  dynkern::set_num_threads(0);
}
BENCHMARK(BM_Kernels_GramTimes)
    ->ArgNames({"kernel", "threads"})
    ->ArgsProduct({{0, 1, 2, 3}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// One test sample against n training samples: the kernel row of a
// one-sample prediction. orient 0: gram_cross(train, test) (n × 1,
// vectorised over the training samples); orient 1: gram_cross(test, train)
// (1 × n, computed transposed by the tile driver). Single thread. n = 1000
// keeps the training features in L2; n = 5000 (0.8–1.1 MB) does not.
void BM_Kernels_Row(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const bool test_first = state.range(1) == 1;
  const Index n = state.range(2);
  dynkern::set_num_threads(1);
  const Matrix train = states(n, 1);
  const Kernel k = make_kernel(which, train);
  const PointSet tr = k.prepare(train);
  const PointSet te = k.prepare(states(1, 9));
  Matrix out = test_first ? Matrix(1, n) : Matrix(n, 1);
  for (auto _ : state) {
    if (test_first) {
      dynkern::gram_cross_into(k, te, tr, out);
    } else {
      dynkern::gram_cross_into(k, tr, te, out);
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::string(kNames[which]) + (test_first ? " 1xn" : " nx1"));
  set_counters(state, static_cast<double>(n), static_cast<double>(n) * k.flops_per_entry());
  dynkern::set_num_threads(0);
}
BENCHMARK(BM_Kernels_Row)
    ->ArgNames({"kernel", "orient", "n"})
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}, {1000, 5000}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

// The kernel part of predicting one sample from a 5000-sample model: prepare
// the sample, then K(x, X_train)·α for 7 joints' α (gram_times_into). Single thread.
void BM_Kernels_PredictOne(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Index n = 5000;
  dynkern::set_num_threads(1);
  const Matrix train = states(n, 1);
  const Kernel k = make_kernel(which, train);
  const PointSet tr = k.prepare(train);
  const Matrix alpha = states(n, 4).leftCols(kDof);
  const Matrix sample = states(1, 9);
  PointSet te = k.prepare(sample);
  Matrix tau(1, kDof);
  for (auto _ : state) {
    k.prepare_into(sample, te);
    dynkern::gram_times_into(k, te, tr, alpha, tau);
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(kNames[which]);
  set_counters(state, static_cast<double>(n), static_cast<double>(n) * (k.flops_per_entry() + 2.0 * kDof));
  dynkern::set_num_threads(0);
}
BENCHMARK(BM_Kernels_PredictOne)->ArgNames({"kernel"})->DenseRange(0, 3)->UseRealTime()->Unit(benchmark::kMicrosecond);

// Per-sample features (cos q, sin q, copies) of 5000 samples.
void BM_Kernels_Prepare(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Matrix X = states(5000, 1);
  const Kernel k = make_kernel(which, X);
  PointSet p = k.prepare(X);
  for (auto _ : state) {
    k.prepare_into(X, p);
    benchmark::DoNotOptimize(p.features.data());
  }
  state.SetLabel(kNames[which]);
  state.counters["samples/s"] = benchmark::Counter(5000.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Kernels_Prepare)->ArgNames({"kernel"})->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

// ---- references -----------------------------------------------------------------

// OpenBLAS dgemm X·Xᵀ (5000 × 21 · 21 × 5000): the inner products alone, the
// core of the dot-product form.
void BM_Kernels_RefDgemm(benchmark::State& state) {
  const Index n = 5000;
  const Index d = 3 * kDof;
  dynkern::set_num_threads(static_cast<int>(state.range(0)));
  const Matrix X = states(n, 1);
  Matrix G = Matrix::Zero(n, n);
  for (auto _ : state) {
    dynkern::blas::gemm('N', 'T', n, n, d, 1.0, X.data(), n, X.data(), n, 0.0, G.data(), n);
    benchmark::DoNotOptimize(G.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, static_cast<double>(n) * n, 2.0 * static_cast<double>(n) * n * d);
  dynkern::set_num_threads(0);
}
BENCHMARK(BM_Kernels_RefDgemm)->ArgNames({"threads"})->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// rbf by the dot-product form: G = X·Xᵀ (OpenBLAS dsyrk, lower), then
// K_ij = exp(−(‖x_i‖² + ‖x_j‖² − 2G_ij)/(2σ)) on the lower triangle with the
// same xsimd exp, clamped at 0, and mirrored.
void dot_form_rbf(const Matrix& X, double sigma, Matrix& K) {
  const Index n = X.rows();
  const Eigen::VectorXd sq = X.rowwise().squaredNorm();
  dynkern::blas::syrk('L', 'N', n, X.cols(), -2.0, X.data(), n, 0.0, K.data(), n);
  const double neg_scale = -0.5 / sigma;
  using dynkern::detail::Vec;
  constexpr Index L = dynkern::detail::kLanes;
#pragma omp parallel for schedule(dynamic, 16)
  for (Index j = 0; j < n; ++j) {
    double* col = K.col(j).data();
    Index i = j;
    for (; i + L <= n; i += L) {
      const Vec d2 = xsimd::max(Vec::load_unaligned(col + i) + Vec::load_unaligned(sq.data() + i) + Vec(sq(j)), Vec(0.0));
      xsimd::exp(d2 * Vec(neg_scale)).store_unaligned(col + i);
    }
    for (; i < n; ++i) col[i] = std::exp(std::max(col[i] + sq(i) + sq(j), 0.0) * neg_scale);
  }
#pragma omp parallel for schedule(dynamic, 16)
  for (Index j = 0; j < n; ++j) {
    for (Index i = 0; i < j; ++i) K(i, j) = K(j, i);
  }
}

// Max |error| of the two forms against a long-double reference (on 20000 fixed pairs and the diagonal).
void accuracy(const Matrix& X, double sigma, const Matrix& Kdiff, const Matrix& Kdot, double& err_diff,
              double& err_dot) {
  err_diff = 0.0;
  err_dot = 0.0;
  dynkern::Rng rng(5);
  const Index n = X.rows();
  for (int s = 0; s < 20000 + n; ++s) {
    const Index i = s < n ? s : static_cast<Index>(rng.uniform(0, static_cast<double>(n)));
    const Index j = s < n ? s : static_cast<Index>(rng.uniform(0, static_cast<double>(n)));
    long double d2 = 0.0L;
    for (Index f = 0; f < X.cols(); ++f) {
      const long double t = static_cast<long double>(X(i, f)) - X(j, f);
      d2 += t * t;
    }
    const long double ref = std::exp(-d2 / (2.0L * sigma));
    err_diff = std::max(err_diff, static_cast<double>(std::fabs(Kdiff(i, j) - ref)));
    err_dot = std::max(err_dot, static_cast<double>(std::fabs(Kdot(i, j) - ref)));
  }
}

void BM_Kernels_RefDotFormRbf(benchmark::State& state) {
  const Index n = state.range(0);
  dynkern::set_num_threads(static_cast<int>(state.range(1)));
  const Matrix X = states(n, 1);
  const double sigma = 3.0;
  Matrix K = Matrix::Zero(n, n);
  for (auto _ : state) {
    dot_form_rbf(X, sigma, K);
    benchmark::DoNotOptimize(K.data());
    benchmark::ClobberMemory();
  }
  // Accuracy of both forms (outside the timed loop). Near-duplicate samples
  // are where the dot-product form cancels: add a few.
  Matrix Xc = X;
  for (Index i = 0; i + 1 < n; i += 97) Xc.row(i + 1) = Xc.row(i).array() + 1e-7;
  const Kernel k = dynkern::RbfKernel(kDof, sigma);
  const Matrix Kdiff = dynkern::gram_symmetric(k, k.prepare(Xc));
  dot_form_rbf(Xc, sigma, K);
  double err_diff = 0.0;
  double err_dot = 0.0;
  accuracy(Xc, sigma, Kdiff, K, err_diff, err_dot);
  state.counters["maxerr_diff"] = err_diff;
  state.counters["maxerr_dot"] = err_dot;
  state.counters["diag_dev_dot"] = (K.diagonal().array() - 1.0).abs().maxCoeff();
  set_counters(state, static_cast<double>(n) * n, 0.0);
  dynkern::set_num_threads(0);
}
BENCHMARK(BM_Kernels_RefDotFormRbf)
    ->ArgNames({"n", "threads"})
    ->ArgsProduct({{5000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The naive scalar double loop (lower triangle, std::exp, mirrored): what the
// tile engine replaces. Single thread.
void BM_Kernels_RefNaiveRbf(benchmark::State& state) {
  const Index n = state.range(0);
  const Matrix X = states(n, 1);
  const Index d = X.cols();
  const double sigma = 3.0;
  Matrix K = Matrix::Zero(n, n);
  for (auto _ : state) {
    for (Index j = 0; j < n; ++j) {
      for (Index i = j; i < n; ++i) {
        double d2 = 0.0;
        for (Index f = 0; f < d; ++f) {
          const double t = X(i, f) - X(j, f);
          d2 += t * t;
        }
        K(i, j) = std::exp(-d2 / (2.0 * sigma));
      }
      for (Index i = 0; i < j; ++i) K(i, j) = K(j, i);
    }
    benchmark::DoNotOptimize(K.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, static_cast<double>(n) * n, 0.0);
}
BENCHMARK(BM_Kernels_RefNaiveRbf)->ArgNames({"n"})->Arg(2000)->Arg(5000)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
