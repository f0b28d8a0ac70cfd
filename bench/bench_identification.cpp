// Parametric identification of a 7-DOF arm from n = 10⁵ samples (the speed
// goals of issue 14: ≤ 0.5 s on 2 cores, ≤ 2 s with the consistency
// constraint active), each measured at 1 and 2 threads:
//
// - Accumulate: the regressor and its normal equations only;
// - LeastSquares: `identify` without the constraint (accumulation, base
//   parameters, least squares, standard errors);
// - Consistent: `identify` by default on data of a consistent robot with
//   noise (the completion: ADMM on the affine set of the least-squares base
//   parameters);
// - Constrained: the same on data of a robot with one impossible link, where
//   no consistent completion exists (phase I proves it, then the barrier
//   method solves the constrained least squares, polished onto its face);
// - Boundary: noise-free data of the consistent robot without friction: the
//   completion lies on the constraint's boundary (viscous = Coulomb = 0),
//   found by the boundary step after ADMM.
//
// Results and the command: docs/identification.md, "Speed".

#include <benchmark/benchmark.h>

#include <cstdint>

#include "dynkern/core/random.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/identification/identify.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/regressor.hpp"

namespace {

using dynkern::Index;
using dynkern::Matrix;
using dynkern::Vector;

constexpr int kDof = 7;
constexpr Index kSamples = 100000;

struct Problem {
  dynkern::RobotModel robot;
  dynkern::Dataset consistent;    // a random robot with friction, noise σ = 0.01 N·m
  dynkern::Dataset inconsistent;  // the same states, torques of π with link 7's I_zz made negative
  dynkern::Dataset frictionless;  // the same states, noise-free torques of π without friction
};

const Problem& problem() {
  static const Problem p = [] {
    Problem q;
    q.robot = dynkern::random_robot(kDof, 7);
    dynkern::SimulationOptions sim;
    sim.friction = true;
    sim.noise = 0.01;
    q.consistent = dynkern::simulate(q.robot, kSamples, 8, {}, sim).data;
    Vector pi = q.robot.parameters();
    pi(10 * 6 + 9) = -0.5;  // link 7: I_zz about its origin < 0, no rigid body
    q.inconsistent = q.consistent;
    q.frictionless = q.consistent;
    Vector rigid = q.robot.parameters();
    rigid.tail(3 * kDof).setZero();
    dynkern::RneaWorkspace ws(q.robot);
    Matrix y(kDof, dynkern::parameter_count(kDof));
    dynkern::Rng rng(9);
    for (Index s = 0; s < kSamples; ++s) {
      const Eigen::RowVectorXd r = q.consistent.X.row(s);
      dynkern::regressor(q.robot, ws, r.segment(0, kDof).transpose(), r.segment(kDof, kDof).transpose(),
                         r.segment(2 * kDof, kDof).transpose(), y);
      for (int j = 0; j < kDof; ++j) q.inconsistent.tau(s, j) = y.row(j).dot(pi) + 0.01 * rng.normal();
      q.frictionless.tau.row(s) = (y * rigid).transpose();
    }
    return q;
  }();
  return p;
}

void set_counters(benchmark::State& state) {
  state.counters["samples/s"] =
      benchmark::Counter(static_cast<double>(kSamples), benchmark::Counter::kIsIterationInvariantRate);
  dynkern::set_num_threads(0);
}

void BM_Identification_Accumulate(benchmark::State& state) {
  const Problem& p = problem();
  dynkern::set_num_threads(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto ne = dynkern::accumulate_normal_equations(p.robot, p.consistent.X, p.consistent.tau);
    benchmark::DoNotOptimize(ne.front().rhs().data());
  }
  set_counters(state);
}

void run_identify(benchmark::State& state, const dynkern::Dataset& data, dynkern::MeanConsistency consistency,
                  dynkern::ConsistencyOutcome expected) {
  const Problem& p = problem();
  dynkern::set_num_threads(static_cast<int>(state.range(0)));
  dynkern::IdentifyOptions o;
  o.consistency = consistency;
  for (auto _ : state) {
    const dynkern::Identification id = dynkern::identify(p.robot, data, o);
    if (id.status != dynkern::Status::Successful || id.fit.outcome != expected) {
      state.SkipWithError("unexpected identification outcome");
      break;
    }
    state.counters["admm_iterations"] = static_cast<double>(id.fit.iterations);
    state.counters["newton_steps"] = static_cast<double>(id.fit.newton_steps);
    state.counters["active_constraints"] = static_cast<double>(id.fit.active_constraints);
    benchmark::DoNotOptimize(id.parameters.data());
  }
  set_counters(state);
}

void BM_Identification_LeastSquares(benchmark::State& state) {
  run_identify(state, problem().consistent, dynkern::MeanConsistency::None, dynkern::ConsistencyOutcome::NotRequested);
}

void BM_Identification_Consistent(benchmark::State& state) {
  run_identify(state, problem().consistent, dynkern::MeanConsistency::Physical, dynkern::ConsistencyOutcome::Completion);
}

void BM_Identification_Constrained(benchmark::State& state) {
  run_identify(state, problem().inconsistent, dynkern::MeanConsistency::Physical,
               dynkern::ConsistencyOutcome::Constrained);
}

void BM_Identification_Boundary(benchmark::State& state) {
  run_identify(state, problem().frictionless, dynkern::MeanConsistency::Physical,
               dynkern::ConsistencyOutcome::Completion);
}

BENCHMARK(BM_Identification_Accumulate)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Identification_LeastSquares)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Identification_Consistent)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Identification_Constrained)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Identification_Boundary)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
