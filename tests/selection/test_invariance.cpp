// The base-joint symmetry prior (SPEC §2, issue "beyond the paper") on simulated robots.
#include <gtest/gtest.h>

#include "dynkern/core/metrics.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/selection/invariance.hpp"

namespace dynkern {
namespace {

SimulatedData simulate_robot(int dof, std::uint64_t robot_seed, Index n, std::uint64_t seed) {
  SimulationOptions o;
  o.normalize = false;
  return simulate(random_robot(dof, robot_seed), n, seed, StateSampling{}, o);
}

double relative_rms(const Matrix& pred, const Matrix& truth) {
  return std::sqrt((pred - truth).squaredNorm() / truth.squaredNorm());
}

TEST(Invariance, IgnoringQ1MovesTheExactLearningBoundaryToFourJoints) {
  // 4 joints: pol's space has (4 + 10)·6⁴ + 3⁴ − 1 = 18224 dimensions, more than
  // 3000 samples; ignoring q₁ shrinks it about sixfold, below 3000.
  const SimulatedData train = simulate_robot(4, 11, 3000, 1);
  const SimulatedData test = simulate_robot(4, 11, 500, 2);
  auto fit_rms = [&](std::vector<int> ignore) {
    KernelParams p;
    p.type = KernelType::Pol;
    p.sigma = 1.0;
    p.ignore_q = std::move(ignore);
    FitOptions o;
    o.joints = {{p, 1e-10}};
    const FitResult r = fit_model(train.data, o);
    EXPECT_EQ(r.status, Status::Successful) << r.message;
    return relative_rms(r.model.predict(test.data.X), test.data.tau);
  };
  const double plain = fit_rms({});
  const double invariant = fit_rms({1});
  EXPECT_LT(invariant, 1e-6);
  EXPECT_GT(plain, 1e-3);
}

TEST(Invariance, CheckFindsQ1IrrelevantAndQ2Relevant) {
  const SimulatedData d = simulate_robot(3, 5, 900, 3);
  InvarianceOptions o;
  o.joint = 1;
  const InvarianceReport q1 = check_invariance(d.data, o);
  EXPECT_TRUE(q1.invariant) << q1.rms_using.transpose() << " vs " << q1.rms_ignoring.transpose();
  EXPECT_EQ(q1.fit_samples + q1.check_samples, 900);
  o.joint = 2;
  const InvarianceReport q2 = check_invariance(d.data, o);
  EXPECT_FALSE(q2.invariant);
  EXPECT_GT(q2.rms_ignoring_all, 2 * q2.rms_using_all);
}

TEST(Invariance, OptionsAreValidated) {
  const SimulatedData d = simulate_robot(2, 5, 100, 3);
  InvarianceOptions o;
  o.joint = 3;
  EXPECT_THROW(check_invariance(d.data, o), InvalidArgument);
  o.joint = 1;
  o.check_fraction = 1.0;
  EXPECT_THROW(check_invariance(d.data, o), InvalidArgument);
}

}  // namespace
}  // namespace dynkern
