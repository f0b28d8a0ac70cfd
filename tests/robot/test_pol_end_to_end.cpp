// SPEC §2's end-to-end check: rigid-body torques of any serial revolute robot
// lie exactly in pol's finite feature space (dimension (N + N(N+1)/2)·6^N +
// 3^N − 1 = 188 for N = 2), so pol KRR with a tiny λ fitted on 1000
// noise-free samples reproduces fresh samples to near machine precision.
// Simulator, kernel, tile engine and solver must all be right for it to pass.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "dynkern/kernels/kernel.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/solvers/cholesky.hpp"
#include "dynkern/tiles/gram.hpp"

namespace {

struct Fit {
  double relative_rms;
  dynkern::Status status;
};

Fit pol_krr_relative_rms(const dynkern::RobotModel& robot, dynkern::Index n_train, dynkern::Index n_test,
                         const dynkern::StateSampling& sampling, double sigma, double lambda) {
  const dynkern::SimulationOptions ideal;  // no friction, no noise
  const auto train = dynkern::simulate(robot, n_train, 1001, sampling, ideal);
  const auto test = dynkern::simulate(robot, n_test, 2002, sampling, ideal);
  const dynkern::Kernel kernel(dynkern::PolKernel(robot.dof(), sigma));
  const dynkern::PointSet xtrain = kernel.prepare(train.data.X);
  dynkern::Matrix k = dynkern::gram_symmetric(kernel, xtrain);
  k.diagonal().array() += lambda;
  const dynkern::CholeskyInfo info = dynkern::cholesky_in_place(k);
  if (info.status != dynkern::Status::Successful) return {0.0, info.status};
  dynkern::Matrix alpha = train.data.tau;  // all joints share the factorization
  dynkern::cholesky_solve_in_place(k, alpha);
  const dynkern::Matrix prediction = dynkern::gram_cross(kernel, kernel.prepare(test.data.X), xtrain) * alpha;
  const double rms = std::sqrt((prediction - test.data.tau).squaredNorm() / static_cast<double>(test.data.tau.size()));
  const double scale = std::sqrt(test.data.tau.squaredNorm() / static_cast<double>(test.data.tau.size()));
  return {rms / scale, dynkern::Status::Successful};
}

TEST(PolEndToEnd, TwoDofRobotIsReproducedToMachinePrecision) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const dynkern::RobotModel robot = dynkern::random_robot(2, seed);
    const Fit fit = pol_krr_relative_rms(robot, 1000, 500, {}, 1.0, 1e-10);
    ASSERT_EQ(fit.status, dynkern::Status::Successful);
    EXPECT_LT(fit.relative_rms, 1e-8) << "robot seed " << seed;
    RecordProperty("relative_rms_seed_" + std::to_string(seed), std::to_string(fit.relative_rms));
    std::printf("robot seed %d: relative RMS %.3g\n", static_cast<int>(seed), fit.relative_rms);
  }
}

TEST(PolEndToEnd, HoldsWithTiltedGravityAndOneDof) {
  // Gravity not along joint 1 makes τ depend on q₁ too: still in the space.
  dynkern::RandomRobotOptions o;
  o.gravity = Eigen::Vector3d(3.0, -2.0, -9.0);
  const Fit two = pol_krr_relative_rms(dynkern::random_robot(2, 9, o), 1000, 500, {}, 1.0, 1e-10);
  ASSERT_EQ(two.status, dynkern::Status::Successful);
  EXPECT_LT(two.relative_rms, 1e-8);
  const Fit one = pol_krr_relative_rms(dynkern::random_robot(1, 9, o), 200, 200, {}, 1.0, 1e-10);
  ASSERT_EQ(one.status, dynkern::Status::Successful);
  EXPECT_LT(one.relative_rms, 1e-8);
}

TEST(PolEndToEnd, FrictionIsNotInThePolSpace) {
  // The counter-check: Coulomb friction (a sign function of q̇) is not a
  // polynomial in q̇, so the same fit is far from exact with friction on.
  const dynkern::RobotModel robot = dynkern::random_robot(2, 1);
  dynkern::SimulationOptions friction;
  friction.friction = true;
  const auto train = dynkern::simulate(robot, 1000, 1001, {}, friction);
  const auto test = dynkern::simulate(robot, 500, 2002, {}, friction);
  const dynkern::Kernel kernel(dynkern::PolKernel(2, 1.0));
  const dynkern::PointSet xtrain = kernel.prepare(train.data.X);
  dynkern::Matrix k = dynkern::gram_symmetric(kernel, xtrain);
  k.diagonal().array() += 1e-6;
  ASSERT_EQ(dynkern::cholesky_in_place(k).status, dynkern::Status::Successful);
  dynkern::Matrix alpha = train.data.tau;
  dynkern::cholesky_solve_in_place(k, alpha);
  const dynkern::Matrix prediction = dynkern::gram_cross(kernel, kernel.prepare(test.data.X), xtrain) * alpha;
  const double rel = (prediction - test.data.tau).norm() / test.data.tau.norm();
  EXPECT_GT(rel, 1e-3);
}

}  // namespace
