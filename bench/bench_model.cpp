// Real-time prediction: the latency of `Predictor::predict` (one sample, all
// N = 7 joints, one thread) for exact models of n = 5000 centres (each
// kernel), Nyström models of m = 1000 centres and a random-feature model,
// next to references measured in the same run: the batch path
// `Model::predict` on one row, and a naive scalar loop over the centres.
// Results and commands: docs/performance.md, "Real-time prediction".
//
// The models are built directly (random centres and coefficients): the
// latency depends only on the sizes, not on the fitted values.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dynkern/core/random.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/identification/identify.hpp"
#include "dynkern/model/model.hpp"
#include "dynkern/model/predictor.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/solvers/random_features.hpp"

#include "bench_states.hpp"

namespace {

using dynkern::Index;
using dynkern::KernelParams;
using dynkern::KernelType;
using dynkern::Matrix;
using dynkern::Model;

constexpr int kDof = 7;

// n robot states (bench_states.hpp).
Matrix states(Index n, std::uint64_t seed) { return dynkern::bench::random_states(n, kDof, seed); }

const char* kNames[] = {"pol", "rbf", "rbfs", "mkl"};

KernelParams params(int which) {
  KernelParams p;
  p.type = static_cast<KernelType>(which);
  p.dof = kDof;
  p.sigma = which == 0 || which == 3 ? 1.0 : 3.0;
  p.sigma_rbfs = 3.0;
  p.delta = 0.5;
  p.trace_scale = 0.02;
  return p;
}

// One expansion part over m centres predicting all 7 joints (one kernel
// shared by the joints), with input and target scaling — an exact model of
// n = m training samples, or a Nyström model of m centres.
Model expansion_model(int which, Index m) {
  Model model;
  model.dof = kDof;
  model.parts.push_back(dynkern::ExpansionPart{dynkern::Kernel(params(which)), {0, 1, 2, 3, 4, 5, 6},
                                              std::vector<double>(kDof, 1e-6), states(m, 1), states(m, 2).leftCols(kDof), {}, {}});
  model.input.divisor = dynkern::Vector::Constant(3 * kDof, 1.5);
  model.target.offset = dynkern::Vector::Constant(kDof, 0.1);
  model.target.scale = dynkern::Vector::Constant(kDof, 2.0);
  model.finalize();
  return model;
}

void set_counters(benchmark::State& state, double centres) {
  state.counters["centres/s"] = benchmark::Counter(centres, benchmark::Counter::kIsIterationInvariantRate);
}

// ---- the real-time predictor ---------------------------------------------------

// One sample per iteration (cycling through 64 states), one thread: the mean
// alone, or with the predictive standard deviation.
void predict_loop(benchmark::State& state, const Model& model, bool with_std = false) {
  dynkern::set_num_threads(1);
  dynkern::Predictor predictor(model, with_std);
  const Matrix samples = states(64, 9);
  std::vector<double> x(3 * kDof), tau(kDof), sd(kDof);
  Index i = 0;
  for (auto _ : state) {
    for (int c = 0; c < 3 * kDof; ++c) x[static_cast<std::size_t>(c)] = samples(i, c);
    i = (i + 1) % samples.rows();
    const dynkern::Status s = with_std ? predictor.predict(x.data(), tau.data(), sd.data())
                                       : predictor.predict(x.data(), tau.data());
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(tau.data());
    benchmark::DoNotOptimize(sd.data());
    benchmark::ClobberMemory();
  }
  dynkern::set_num_threads(0);
}

// Exact model, n = 5000 centres, each kernel.
void BM_Model_PredictOne(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Index m = state.range(1);
  const Model model = expansion_model(which, m);
  predict_loop(state, model);
  state.SetLabel(kNames[which]);
  set_counters(state, static_cast<double>(m));
}
BENCHMARK(BM_Model_PredictOne)
    ->ArgNames({"kernel", "m"})
    ->ArgsProduct({{0, 1, 2, 3}, {5000, 1000, 256, 32}})
    ->Unit(benchmark::kMicrosecond);

// Seven parts of 5000 centres each: an exact model whose joints chose their
// own kernel parameters in cross-validation (one expansion per joint).
void BM_Model_PredictOnePerJointKernels(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Index m = 5000;
  Model model;
  model.dof = kDof;
  const Matrix centres = states(m, 1);
  for (int j = 0; j < kDof; ++j) {
    KernelParams p = params(which);
    p.sigma *= 1.0 + 0.1 * j;
    model.parts.push_back(dynkern::ExpansionPart{dynkern::Kernel(p), {j}, {1e-6}, centres, states(m, 2 + j).leftCols(1), {}, {}});
  }
  model.finalize();
  predict_loop(state, model);
  state.SetLabel(kNames[which]);
  set_counters(state, static_cast<double>(m * kDof));
}
BENCHMARK(BM_Model_PredictOnePerJointKernels)->ArgNames({"kernel"})->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

// Random features: D features (rbfs, or mkl with random pol features).
void BM_Model_PredictOneFeatures(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Index D = state.range(1);
  dynkern::RandomFeatureOptions o;
  o.features = D;
  o.pol = dynkern::PolFeatures::Random;
  Model model;
  model.dof = kDof;
  dynkern::FeaturePart part;
  part.map = dynkern::make_feature_map(dynkern::Kernel(params(which)), states(500, 3), o);
  part.joints = {0, 1, 2, 3, 4, 5, 6};
  part.lambda.assign(kDof, 1e-6);
  part.weights = states(part.map.dimension(), 4).leftCols(kDof);
  model.parts.push_back(part);
  model.finalize();
  predict_loop(state, model);
  state.SetLabel(kNames[which]);
  state.counters["features/s"] = benchmark::Counter(static_cast<double>(D), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Model_PredictOneFeatures)->ArgNames({"kernel", "D"})->ArgsProduct({{2, 3}, {1000}})->Unit(benchmark::kMicrosecond);

// ---- the predictive variance (docs/uncertainty.md, "Latency") --------------------

// A lower-triangular factor with a dominant diagonal (latency depends on the
// size only; the dominant diagonal keeps the variance positive).
Matrix synthetic_factor(Index m, std::uint64_t seed) {
  Matrix l = Matrix::Zero(m, m);
  for (Index j = 0; j < m; ++j) {
    for (Index i = j + 1; i < m; ++i) l(i, j) = 1e-3 * std::sin(static_cast<double>(7 * i + 3 * j + seed)) / static_cast<double>(m);
    l(j, j) = 10.0 * std::sqrt(static_cast<double>(m));
  }
  return l;
}

// The variance record of a part with one λ for all joints: exact (factors
// only) or DTC (a prior factor too).
dynkern::PartVariance synthetic_variance(Index m, bool dtc) {
  dynkern::PartVariance v;
  v.signal.assign(kDof, 0.5);
  v.factors.lambdas = {1e-6};
  v.factors.factors = {synthetic_factor(m, 5)};
  if (dtc) v.factors.prior = synthetic_factor(m, 6);
  return v;
}

// Mean and predictive std of one sample: exact (n = m, one factor of K + λI)
// or Nyström DTC (m centres: L and R), each kernel.
void BM_Model_PredictOneStd(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Index m = state.range(1);
  const bool dtc = state.range(2) != 0;
  Model model = expansion_model(which, m);
  std::get<dynkern::ExpansionPart>(model.parts[0]).variance = synthetic_variance(m, dtc);
  model.finalize();
  predict_loop(state, model, true);
  state.SetLabel(std::string(kNames[which]) + (dtc ? " nystrom" : " exact"));
  set_counters(state, static_cast<double>(m));
  state.counters["factor MB"] = 8e-6 * static_cast<double>(m) * static_cast<double>(m) / 2.0 * (dtc ? 2.0 : 1.0);
}
BENCHMARK(BM_Model_PredictOneStd)
    ->ArgNames({"kernel", "m", "dtc"})
    ->ArgsProduct({{1, 3}, {5000, 1000}, {0}})
    ->ArgsProduct({{1, 3}, {1000, 256}, {1}})
    ->Unit(benchmark::kMicrosecond);

// Random features, D = 1000: mean and std (one factor of ZᵀZ + λI).
void BM_Model_PredictOneStdFeatures(benchmark::State& state) {
  const Index D = state.range(0);
  dynkern::RandomFeatureOptions o;
  o.features = D;
  Model model;
  model.dof = kDof;
  dynkern::FeaturePart part;
  part.map = dynkern::make_feature_map(dynkern::Kernel(params(2)), states(500, 3), o);
  part.joints = {0, 1, 2, 3, 4, 5, 6};
  part.lambda.assign(kDof, 1e-6);
  part.weights = states(part.map.dimension(), 4).leftCols(kDof);
  part.variance.signal.assign(kDof, 0.5);
  part.variance.factors.lambdas = {1e-6};
  part.variance.factors.factors = {synthetic_factor(part.map.dimension(), 7)};
  model.parts.push_back(part);
  model.finalize();
  predict_loop(state, model, true);
  state.SetLabel("rbfs");
}
BENCHMARK(BM_Model_PredictOneStdFeatures)->ArgNames({"D"})->Arg(1000)->Unit(benchmark::kMicrosecond);

// The floor of an O(n²) variance per sample: reading the n²/2 doubles of one
// triangular factor once (Eigen's vectorised, unrolled sum: no dependency
// chain to wait for), one thread.
void BM_Model_RefStreamTriangle(benchmark::State& state) {
  const Index n = state.range(0);
  const dynkern::Vector values = dynkern::Vector::Constant(n * (n + 1) / 2, 1e-3);
  for (auto _ : state) {
    double s = values.sum();
    benchmark::DoNotOptimize(s);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(values.size()) * 8);
}
BENCHMARK(BM_Model_RefStreamTriangle)->Arg(5000)->Arg(1000)->Arg(256)->Unit(benchmark::kMicrosecond);

// ---- references -------------------------------------------------------------------

// The batch path on one row: Model::predict (prepare, gram_times, allocation
// of its temporaries), the same model and thread count.
void BM_Model_RefBatchPredictOne(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Index m = state.range(1);
  const Model model = expansion_model(which, m);
  dynkern::set_num_threads(1);
  const Matrix samples = states(64, 9);
  Index i = 0;
  for (auto _ : state) {
    const Matrix tau = model.predict(samples.row(i));
    i = (i + 1) % samples.rows();
    benchmark::DoNotOptimize(tau.data());
  }
  dynkern::set_num_threads(0);
  state.SetLabel(kNames[which]);
  set_counters(state, static_cast<double>(m));
}
BENCHMARK(BM_Model_RefBatchPredictOne)
    ->ArgNames({"kernel", "m"})
    ->ArgsProduct({{0, 1, 2, 3}, {5000, 1000}})
    ->Unit(benchmark::kMicrosecond);

// A naive scalar loop: for each centre, the kernel from SPEC §2 on the raw
// inputs (std::cos, std::exp per entry), then the 7 coefficient products.
double naive_kernel(int which, const double* x, const double* c, double sigma) {
  const int N = kDof;
  auto pol = [&] {
    double prod = 1.0;
    for (int i = 0; i < N; ++i) prod *= (std::cos(x[i] - c[i]) + sigma) / (1.0 + sigma);
    const double ks = prod - std::pow(sigma / (1.0 + sigma), N) + 1.0;
    double vel = 0.0;
    double acc = 0.0;
    for (int i = 0; i < N; ++i) {
      vel += x[N + i] * c[N + i];
      acc += x[2 * N + i] * c[2 * N + i];
    }
    return (acc / N + (vel / N) * (vel / N)) * ks * ks + ks - 1.0;
  };
  auto rbfs = [&](double s) {
    double d2 = 0.0;
    for (int i = 0; i < N; ++i) {
      const double dc = std::cos(x[i]) - std::cos(c[i]);
      const double ds = std::sin(x[i]) - std::sin(c[i]);
      d2 += dc * dc + ds * ds;
    }
    for (int i = N; i < 3 * N; ++i) d2 += (x[i] - c[i]) * (x[i] - c[i]);
    return std::exp(-d2 / (2.0 * s));
  };
  switch (which) {
    case 0: return pol();
    case 1: {
      double d2 = 0.0;
      for (int i = 0; i < 3 * N; ++i) d2 += (x[i] - c[i]) * (x[i] - c[i]);
      return std::exp(-d2 / (2.0 * sigma));
    }
    case 2: return rbfs(sigma);
    default: return 0.5 * 0.02 * pol() + 0.5 * rbfs(3.0);
  }
}

void BM_Model_RefNaiveLoop(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Index m = state.range(1);
  const Matrix centres_cm = states(m, 1);
  // Row-major centres: one centre's 21 values contiguous.
  std::vector<double> centres(static_cast<std::size_t>(m * 3 * kDof));
  for (Index j = 0; j < m; ++j) {
    for (int c = 0; c < 3 * kDof; ++c) centres[static_cast<std::size_t>(j * 3 * kDof + c)] = centres_cm(j, c);
  }
  const Matrix alpha = states(m, 2).leftCols(kDof);
  std::vector<double> alpha_rm(static_cast<std::size_t>(m * kDof));
  for (Index j = 0; j < m; ++j) {
    for (int c = 0; c < kDof; ++c) alpha_rm[static_cast<std::size_t>(j * kDof + c)] = alpha(j, c);
  }
  const double sigma = params(which).sigma;
  const Matrix samples = states(64, 9);
  std::vector<double> x(3 * kDof);
  double tau[kDof];
  Index i = 0;
  for (auto _ : state) {
    for (int c = 0; c < 3 * kDof; ++c) x[static_cast<std::size_t>(c)] = samples(i, c) / 1.5;
    i = (i + 1) % samples.rows();
    for (double& t : tau) t = 0.0;
    for (Index j = 0; j < m; ++j) {
      const double k = naive_kernel(which, x.data(), centres.data() + j * 3 * kDof, sigma);
      for (int c = 0; c < kDof; ++c) tau[c] += alpha_rm[static_cast<std::size_t>(j * kDof + c)] * k;
    }
    for (double& t : tau) t = 0.1 + 2.0 * t;
    benchmark::DoNotOptimize(tau);
    benchmark::ClobberMemory();
  }
  state.SetLabel(kNames[which]);
  set_counters(state, static_cast<double>(m));
}
BENCHMARK(BM_Model_RefNaiveLoop)
    ->ArgNames({"kernel", "m"})
    ->ArgsProduct({{0, 1, 2, 3}, {5000, 1000}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

// The physics mean (a RigidBodyPart alone, N = 7, lumped random π, with
// input and target scaling): the Predictor's O(N) RNEA with π and the
// friction, against the plain RNEA of the same chain (the simulator's
// robot, no friction) on the same states. Goal: ≤ 2 µs per sample.
dynkern::RobotModel mean_robot() { return dynkern::random_robot(kDof, 1); }

// The mean's model: lumped random π; with `variance`, a random positive
// definite Σ_β on the robot's base columns (b = 66 of 91 for this arm).
Model mean_model(bool variance) {
  const dynkern::RobotModel robot = mean_robot();
  dynkern::Rng rng(3);
  dynkern::RigidBodyPart part;
  part.robot = robot;
  part.parameters = robot.parameters();
  for (Index k = 0; k < part.parameters.size(); ++k) part.parameters(k) += rng.uniform(-0.1, 0.1);
  for (int j = 0; j < kDof; ++j) {
    part.joints.push_back(j);
    part.lambda.push_back(0.0);
  }
  if (variance) {
    const std::vector<Index> columns = dynkern::MeanTerms{}.columns(kDof);
    for (Index k : dynkern::robot_base_parameters(robot, columns).independent) {
      part.covariance_columns.push_back(columns[static_cast<std::size_t>(k)]);
    }
    const auto b = static_cast<Index>(part.covariance_columns.size());
    const Matrix g = Matrix::NullaryExpr(b, b, [&](Index, Index) { return rng.uniform(-1.0, 1.0); });
    part.covariance = 1e-4 * (g * g.transpose() + Matrix::Identity(b, b));
    part.residual_variance.assign(kDof, 1e-2);
  }
  Model model;
  model.dof = kDof;
  model.parts.emplace_back(part);
  model.input.divisor = dynkern::Vector::Constant(3 * kDof, 1.5);
  model.target.offset = dynkern::Vector::Constant(kDof, 0.1);
  model.target.scale = dynkern::Vector::Constant(kDof, 2.0);
  model.finalize();
  return model;
}

void BM_Model_PredictOneRigidBody(benchmark::State& state) {
  const Model model = mean_model(false);
  dynkern::set_num_threads(1);
  dynkern::Predictor predictor(model);
  const Matrix x = states(256, 9).transpose();  // column i: sample i
  std::vector<double> tau(kDof);
  Index i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(predictor.predict(x.col(i).data(), tau.data()));
    benchmark::ClobberMemory();
    i = (i + 1) % x.cols();
  }
  state.SetLabel("Predictor, rigid-body part (RNEA with lumped pi + friction)");
}
BENCHMARK(BM_Model_PredictOneRigidBody)->Unit(benchmark::kMicrosecond);

// The same with the predictive std: the regressor pass and N quadratic forms in Σ_β.
void BM_Model_PredictOneStdRigidBody(benchmark::State& state) {
  const Model model = mean_model(true);
  dynkern::set_num_threads(1);
  dynkern::Predictor predictor(model);
  const Matrix x = states(256, 9).transpose();
  std::vector<double> tau(kDof), sd(kDof);
  Index i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(predictor.predict(x.col(i).data(), tau.data(), sd.data()));
    benchmark::ClobberMemory();
    i = (i + 1) % x.cols();
  }
  state.counters["b"] = static_cast<double>(model.parts_of<dynkern::RigidBodyPart>().front()->covariance_columns.size());
  state.SetLabel("Predictor, rigid-body part with its std (regressor + N quadratic forms in Sigma_beta)");
}
BENCHMARK(BM_Model_PredictOneStdRigidBody)->Unit(benchmark::kMicrosecond);

void BM_Model_RefRnea(benchmark::State& state) {
  const dynkern::RobotModel dh = mean_robot();
  const dynkern::RobotModel robot(dh.joints(), dh.gravity());  // the general chain, as the part's
  dynkern::RneaWorkspace ws(robot);
  const Matrix x = states(256, 9).transpose();
  std::vector<double> tau(kDof);
  Index i = 0;
  for (auto _ : state) {
    const double* s = x.col(i).data();
    dynkern::rnea(robot, ws, s, s + kDof, s + 2 * kDof, tau.data());
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
    i = (i + 1) % x.cols();
  }
  state.SetLabel("plain RNEA of the same chain (reference)");
}
BENCHMARK(BM_Model_RefRnea)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
