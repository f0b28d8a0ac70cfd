// Robot simulator benchmarks: inverse dynamics per call (DH fast path and
// general chain) against KDL's ChainIdSolver_RNE in the same program, the
// rigid-body regressor against N·10 RNEA evaluations and one RNEA, and
// data-set generation.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include "dynkern/core/random.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/regressor.hpp"
#include "dynkern/robot/rnea.hpp"
#include "core/memory.hpp"
#include "robot/random_chain.hpp"
#include "robot/reference_dynamics.hpp"
#include "robot/trig.hpp"

namespace {

// A pool of random states, cycled through so that branch predictors and
// caches see realistic inputs (not one repeated state).
struct States {
  int dof;
  int count;
  std::vector<double> q, qd, qdd;
  States(int n, int m) : dof(n), count(m), q(n * m), qd(n * m), qdd(n * m) {
    dynkern::Rng rng(12345);
    for (int i = 0; i < n * m; ++i) {
      q[i] = rng.uniform(-3.14159, 3.14159);
      qd[i] = rng.uniform(-2.0, 2.0);
      qdd[i] = rng.uniform(-4.0, 4.0);
    }
  }
};

constexpr int kPool = 256;

// Runs `call(q, qd, qdd)` on the pool's states in turn, one per iteration.
template <class Call>
void cycle_states(benchmark::State& state, const States& s, Call call) {
  int k = 0;
  for (auto _ : state) {
    const int o = s.dof * k;
    call(s.q.data() + o, s.qd.data() + o, s.qdd.data() + o);
    benchmark::ClobberMemory();
    k = (k + 1) % kPool;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Robot_Rnea(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const dynkern::RobotModel robot = dynkern::random_robot(n, 1);
  dynkern::RneaWorkspace ws(robot);
  std::vector<double> tau(n);
  cycle_states(state, States(n, kPool), [&](const double* q, const double* qd, const double* qdd) {
    dynkern::rnea(robot, ws, q, qd, qdd, tau.data());
    benchmark::DoNotOptimize(tau.data());
  });
}
BENCHMARK(BM_Robot_Rnea)->DenseRange(1, 7);

// The general-chain recursion on the same DH robots (their joints), and on
// lumped parameters (an arbitrary π, as a physics-mean predictor uses).
void BM_Robot_RneaChain(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const dynkern::RobotModel dh = dynkern::random_robot(n, 1);
  dynkern::RobotModel robot(dh.joints(), dh.gravity());
  if (state.range(1) == 1) {
    dynkern::Rng rng(3);
    dynkern::Vector pi(dynkern::parameter_count(n));
    for (dynkern::Index k = 0; k < pi.size(); ++k) pi(k) = rng.uniform(-1.0, 1.0);
    robot = robot.with_parameters(pi);
  }
  dynkern::RneaWorkspace ws(robot);
  std::vector<double> tau(n);
  cycle_states(state, States(n, kPool), [&](const double* q, const double* qd, const double* qdd) {
    dynkern::rnea(robot, ws, q, qd, qdd, tau.data());
    benchmark::DoNotOptimize(tau.data());
  });
  state.SetLabel(state.range(1) == 1 ? "lumped random pi" : "DH robot as a general chain");
}
BENCHMARK(BM_Robot_RneaChain)->ArgsProduct({{1, 3, 7}, {0, 1}});

// Y(q, q̇, q̈), N × 13N, of one sample (argument N).
void BM_Robot_Regressor(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const dynkern::RobotModel robot = dynkern::test::random_chain(n, 1, false);
  dynkern::RneaWorkspace ws(robot);
  dynkern::Matrix y(n, dynkern::parameter_count(n));
  cycle_states(state, States(n, kPool), [&](const double* q, const double* qd, const double* qdd) {
    dynkern::regressor(robot, ws, q, qd, qdd, y.data(), n);
    benchmark::DoNotOptimize(y.data());
  });
}
BENCHMARK(BM_Robot_Regressor)->DenseRange(1, 7);

// The rigid-body part of Y the naive way: one RNEA per link parameter, the
// robot with π = e_k giving column k (N·10 evaluations per sample).
void BM_Robot_RegressorByRnea(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const dynkern::RobotModel robot = dynkern::test::random_chain(n, 1, false);
  const dynkern::Index p = dynkern::parameter_count(n);
  std::vector<dynkern::RobotModel> unit;
  for (int c = 0; c < dynkern::kLinkParameters * n; ++c) unit.push_back(robot.with_parameters(dynkern::Vector::Unit(p, c)));
  dynkern::RneaWorkspace ws(robot);
  dynkern::Matrix y(n, p);
  cycle_states(state, States(n, kPool), [&](const double* q, const double* qd, const double* qdd) {
    for (int c = 0; c < dynkern::kLinkParameters * n; ++c) {
      dynkern::rnea(unit[static_cast<std::size_t>(c)], ws, q, qd, qdd, y.col(c).data());
    }
    benchmark::DoNotOptimize(y.data());
  });
}
BENCHMARK(BM_Robot_RegressorByRnea)->DenseRange(1, 7);

void BM_Robot_KdlRne(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const dynkern::RobotModel robot = dynkern::random_robot(n, 1);
  const KDL::Chain chain = dynkern::test::kdl_chain(robot);
  KDL::ChainIdSolver_RNE solver(chain, dynkern::test::kdl_gravity(robot));
  const States s(n, kPool);
  std::vector<KDL::JntArray> q(kPool, KDL::JntArray(n)), qd(kPool, KDL::JntArray(n)), qdd(kPool, KDL::JntArray(n));
  for (int k = 0; k < kPool; ++k) {
    for (int i = 0; i < n; ++i) {
      q[k](i) = s.q[n * k + i];
      qd[k](i) = s.qd[n * k + i];
      qdd[k](i) = s.qdd[n * k + i];
    }
  }
  KDL::JntArray tau(n);
  const KDL::Wrenches f_ext(static_cast<std::size_t>(n), KDL::Wrench::Zero());
  int k = 0;
  for (auto _ : state) {
    solver.CartToJnt(q[k], qd[k], qdd[k], f_ext, tau);
    benchmark::DoNotOptimize(tau.data.data());
    benchmark::ClobberMemory();
    k = (k + 1) % kPool;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Robot_KdlRne)->DenseRange(1, 7);

// The joint trigonometry of one 7/8-joint RNEA call: the simulator's own
// vectorised sincos against the C library's sin and cos.
void BM_Robot_JointTrig(benchmark::State& state) {
  const bool own = state.range(0) == 1;
  alignas(64) double x[8 * kPool];
  dynkern::Rng rng(5);
  for (double& v : x) v = rng.uniform(-4.0, 4.0);
  alignas(64) double s[8], c[8];
  int k = 0;
  for (auto _ : state) {
    const double* a = x + 8 * k;
    if (own) {
      dynkern::detail::sincos_array(a, 8, s, c);
    } else {
      for (int i = 0; i < 8; ++i) {
        s[i] = std::sin(a[i]);
        c[i] = std::cos(a[i]);
      }
    }
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(c);
    benchmark::ClobberMemory();
    k = (k + 1) % kPool;
  }
  state.SetLabel(own ? "dynkern sincos, 8 angles" : "libm sin+cos, 8 angles");
  state.SetItemsProcessed(state.iterations() * 8);
}
BENCHMARK(BM_Robot_JointTrig)->Arg(1)->Arg(0);

constexpr dynkern::Index kDatasetSamples = 1000000;

// First touch of a fresh 280 MB block (the size of a 10^6-sample 7-DOF
// data set with its clean torques), one byte per 4 KiB page, without (0) and
// with (1) the huge-page hint `simulate` gives its outputs.
void BM_Robot_FirstTouch(benchmark::State& state) {
  const std::size_t bytes = static_cast<std::size_t>(kDatasetSamples) * 35 * sizeof(double);
  for (auto _ : state) {
    auto* p = static_cast<char*>(std::malloc(bytes));
    if (state.range(0) == 1) dynkern::detail::advise_huge_pages(p, bytes);
    for (std::size_t i = 0; i < bytes; i += 4096) p[i] = 1;
    benchmark::DoNotOptimize(p);
    std::free(p);
  }
  state.SetLabel(state.range(0) == 1 ? "MADV_HUGEPAGE" : "plain malloc");
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_Robot_FirstTouch)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// The whole `dynkern simulate` pipeline in memory: 10^6 states of a 7-DOF
// robot, RNEA + friction, normalisation, Gaussian noise (argument: threads).
void BM_Robot_Dataset(benchmark::State& state) {
  const dynkern::RobotModel robot = dynkern::random_robot(7, 1);
  dynkern::SimulationOptions options;
  options.friction = true;
  options.normalize = true;
  options.noise = 0.05;
  dynkern::set_num_threads(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    dynkern::SimulatedData sim = dynkern::simulate(robot, kDatasetSamples, 2, {}, options);
    benchmark::DoNotOptimize(sim.data.tau.data());
  }
  dynkern::set_num_threads(0);
  state.SetItemsProcessed(state.iterations() * kDatasetSamples);
}
BENCHMARK(BM_Robot_Dataset)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Reference: the same states with KDL's RNE, one thread (no friction,
// normalisation or noise — the torques alone).
void BM_Robot_DatasetKdl(benchmark::State& state) {
  const dynkern::RobotModel robot = dynkern::random_robot(7, 1);
  const KDL::Chain chain = dynkern::test::kdl_chain(robot);
  KDL::ChainIdSolver_RNE solver(chain, dynkern::test::kdl_gravity(robot));
  const dynkern::StateSampler sampler(7, 2, {});
  KDL::JntArray q(7), qd(7), qdd(7), tau(7);
  const KDL::Wrenches f_ext(7, KDL::Wrench::Zero());
  dynkern::Matrix out(kDatasetSamples, 7);
  for (auto _ : state) {
    for (dynkern::Index s = 0; s < kDatasetSamples; ++s) {
      sampler.sample(s, q.data.data(), qd.data.data(), qdd.data.data());
      solver.CartToJnt(q, qd, qdd, f_ext, tau);
      for (int i = 0; i < 7; ++i) out(s, i) = tau(i);
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kDatasetSamples);
}
BENCHMARK(BM_Robot_DatasetKdl)->UseRealTime()->Unit(benchmark::kMillisecond);

// Writing the 10^6-sample, 28-column data set as CSV (17 significant digits,
// atomic), measured apart from its generation (argument: threads).
void BM_Robot_DatasetCsv(benchmark::State& state) {
  const dynkern::RobotModel robot = dynkern::random_robot(7, 1);
  const dynkern::SimulatedData sim = dynkern::simulate(robot, kDatasetSamples, 2, {}, {});
  const std::string path = (std::filesystem::temp_directory_path() / "dynkern_bench_robot.csv").string();
  dynkern::set_num_threads(static_cast<int>(state.range(0)));
  for (auto _ : state) dynkern::write_dataset_csv(path, sim.data);
  dynkern::set_num_threads(0);
  state.counters["MB/s"] = benchmark::Counter(static_cast<double>(std::filesystem::file_size(path)) * 1e-6,
                                              benchmark::Counter::kIsIterationInvariantRate);
  std::remove(path.c_str());
  state.SetItemsProcessed(state.iterations() * kDatasetSamples);
}
BENCHMARK(BM_Robot_DatasetCsv)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Reference: a naive single-threaded std::ofstream << loop, 17 digits.
void BM_Robot_DatasetCsvNaive(benchmark::State& state) {
  const dynkern::RobotModel robot = dynkern::random_robot(7, 1);
  const dynkern::SimulatedData sim = dynkern::simulate(robot, kDatasetSamples, 2, {}, {});
  const std::string path = (std::filesystem::temp_directory_path() / "dynkern_bench_robot_naive.csv").string();
  for (auto _ : state) {
    std::ofstream out(path);
    out.precision(17);
    for (dynkern::Index r = 0; r < kDatasetSamples; ++r) {
      for (int c = 0; c < 21; ++c) out << sim.data.X(r, c) << ',';
      for (int c = 0; c < 7; ++c) out << sim.data.tau(r, c) << (c < 6 ? ',' : '\n');
    }
  }
  std::remove(path.c_str());
  state.SetItemsProcessed(state.iterations() * kDatasetSamples);
}
BENCHMARK(BM_Robot_DatasetCsvNaive)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
