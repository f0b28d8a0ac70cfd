// Robot simulator benchmarks: inverse dynamics per call against KDL's
// ChainIdSolver_RNE in the same program, and data-set generation.
#include <benchmark/benchmark.h>

#include <vector>

#include "dynkern/core/random.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/rnea.hpp"
#include "robot/reference_dynamics.hpp"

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

void BM_Robot_Rnea(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const dynkern::RobotModel robot = dynkern::random_robot(n, 1);
  dynkern::RneaWorkspace ws(robot);
  const States s(n, kPool);
  std::vector<double> tau(n);
  int k = 0;
  for (auto _ : state) {
    const int o = n * k;
    dynkern::rnea(robot, ws, s.q.data() + o, s.qd.data() + o, s.qdd.data() + o, tau.data());
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
    k = (k + 1) % kPool;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Robot_Rnea)->DenseRange(1, 7);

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

}  // namespace

BENCHMARK_MAIN();
