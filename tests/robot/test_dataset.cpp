// Simulated data sets: torques = RNEA (+ friction) per sample, normalisation,
// noise, determinism at 1 and 2 threads, and the stored-scale rules.
#include <gtest/gtest.h>

#include <cmath>

#include "dynkern/core/error.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/rnea.hpp"
#include "robot/random_chain.hpp"

namespace {

using dynkern::Matrix;
using dynkern::RobotModel;
using dynkern::SimulationOptions;
using dynkern::StateSampling;
using Eigen::VectorXd;

// Torques of every row of X recomputed one by one through the public API.
Matrix reference_torques(const RobotModel& robot, const Matrix& x, bool friction) {
  const int n = robot.dof();
  dynkern::RneaWorkspace ws(robot);
  Matrix tau(x.rows(), n);
  for (dynkern::Index s = 0; s < x.rows(); ++s) {
    const VectorXd q = x.row(s).segment(0, n).transpose();
    const VectorXd qd = x.row(s).segment(n, n).transpose();
    const VectorXd qdd = x.row(s).segment(2 * n, n).transpose();
    VectorXd t(n);
    dynkern::rnea(robot, ws, q, qd, qdd, t);
    if (friction) dynkern::add_friction_torques(robot, qd, t);
    tau.row(s) = t.transpose();
  }
  return tau;
}

TEST(Simulate, TorquesAreRneaPlusFrictionOfTheStates) {
  const RobotModel robot = dynkern::random_robot(4, 3);
  for (bool friction : {false, true}) {
    SimulationOptions o;
    o.friction = friction;
    const auto sim = dynkern::simulate(robot, 500, 8, {}, o);
    EXPECT_EQ(sim.data.dof, 4);
    EXPECT_EQ(sim.data.X, dynkern::sample_states(4, 500, 8));
    const Matrix expected = reference_torques(robot, sim.data.X, friction);
    EXPECT_LE((sim.data.tau - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff());
    EXPECT_EQ(sim.data.tau, sim.clean_tau);  // no noise
    EXPECT_TRUE(sim.torque_scale.empty());
  }
}

TEST(Simulate, GeneralChainWithPrismaticJointsInItsJointRanges) {
  const RobotModel robot = dynkern::test::random_chain(5, 31);
  const StateSampling sampling = dynkern::joint_sampling(robot);
  SimulationOptions o;
  o.friction = true;
  const auto sim = dynkern::simulate(robot, 400, 2, sampling, o);
  EXPECT_EQ(sim.data.X, dynkern::sample_states(5, 400, 2, sampling));
  const Matrix rigid = reference_torques(robot, sim.data.X, false);
  for (dynkern::Index s = 0; s < 400; ++s) {
    for (int i = 0; i < 5; ++i) {
      const dynkern::Joint& j = robot.joint(i);
      const double v = sim.data.X(s, 5 + i);
      const double expected = rigid(s, i) + j.viscous * v + j.coulomb * (v > 0 ? 1.0 : -1.0);
      EXPECT_NEAR(sim.data.tau(s, i), expected, 1e-12 * (1.0 + std::abs(expected)));
      EXPECT_GE(sim.data.X(s, i), sampling.q_of(i).lo);
      EXPECT_LE(sim.data.X(s, i), sampling.q_of(i).hi);
    }
  }
}

TEST(Simulate, RefusesRobotsWithoutPhysicalMassProperties) {
  const RobotModel robot = dynkern::test::random_chain(3, 32);
  Eigen::VectorXd pi = robot.parameters();
  pi(10) = -0.5;  // link 2's mass
  try {
    dynkern::simulate(robot.with_parameters(pi), 10, 1, {}, {});
    FAIL() << "no exception";
  } catch (const dynkern::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "link 2 (l2): mass: expected a finite value > 0, got -0.5");
  }
}

TEST(Simulate, NormalisesEachJointByItsLargestNoiseFreeTorque) {
  const RobotModel robot = dynkern::random_robot(3, 4);
  SimulationOptions raw;
  raw.friction = true;
  SimulationOptions norm = raw;
  norm.normalize = true;
  norm.noise = 0.05;
  const auto a = dynkern::simulate(robot, 2000, 1, {}, raw);
  const auto b = dynkern::simulate(robot, 2000, 1, {}, norm);
  ASSERT_EQ(b.torque_scale.size(), 3u);
  EXPECT_FALSE(b.scale_from_robot);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(b.torque_scale[static_cast<std::size_t>(i)], a.clean_tau.col(i).cwiseAbs().maxCoeff());
    EXPECT_EQ(b.clean_tau.col(i).cwiseAbs().maxCoeff(), 1.0);  // x / max|x| hits ±1 exactly
    for (dynkern::Index s = 0; s < 2000; ++s) {
      ASSERT_EQ(b.clean_tau(s, i), a.clean_tau(s, i) / b.torque_scale[static_cast<std::size_t>(i)]);
    }
  }
}

TEST(Simulate, NoiseIsGaussianWithTheRequestedDeviationAndSharesTheStates) {
  const RobotModel robot = dynkern::random_robot(2, 5);
  SimulationOptions clean;
  clean.normalize = true;
  SimulationOptions noisy = clean;
  noisy.noise = 0.05;
  const dynkern::Index m = 40000;
  const auto a = dynkern::simulate(robot, m, 6, {}, clean);
  const auto b = dynkern::simulate(robot, m, 6, {}, noisy);
  EXPECT_EQ(a.data.X, b.data.X);          // noise does not touch the states
  EXPECT_EQ(a.clean_tau, b.clean_tau);    // nor the noise-free torques
  EXPECT_EQ(a.torque_scale, b.torque_scale);
  const Matrix e = b.data.tau - b.clean_tau;
  for (int i = 0; i < 2; ++i) {
    const double mean = e.col(i).mean();
    const double sd = std::sqrt((e.col(i).array() - mean).square().mean());
    EXPECT_NEAR(mean, 0.0, 6.0 * 0.05 / std::sqrt(static_cast<double>(m)));
    EXPECT_NEAR(sd, 0.05, 6.0 * 0.05 / std::sqrt(2.0 * static_cast<double>(m)));
    // The noise is a stream of its own: uncorrelated with the states.
    const auto q = b.data.X.col(i).array() - b.data.X.col(i).mean();
    const double r = ((e.col(i).array() - mean) * q).mean() / (sd * std::sqrt(q.square().mean()));
    EXPECT_LT(std::abs(r), 6.0 / std::sqrt(static_cast<double>(m)));
  }
  // Joints get independent noise.
  const double r01 = (e.col(0).array() * e.col(1).array()).mean() / (0.05 * 0.05);
  EXPECT_LT(std::abs(r01), 6.0 / std::sqrt(static_cast<double>(m)));
  // Without normalisation the noise is in N·m, added to the raw torques.
  SimulationOptions raw_noisy;
  raw_noisy.noise = 0.5;
  const auto c = dynkern::simulate(robot, 1000, 6, {}, raw_noisy);
  const Matrix raw = reference_torques(robot, c.data.X, false);
  EXPECT_LE((c.clean_tau - raw).cwiseAbs().maxCoeff(), 1e-12 * raw.cwiseAbs().maxCoeff());
  const double sd_raw = std::sqrt((c.data.tau - c.clean_tau).array().square().mean());
  EXPECT_NEAR(sd_raw, 0.5, 0.05);
}

TEST(Simulate, BitwiseIdenticalAtOneAndTwoThreads) {
  const RobotModel robot = dynkern::random_robot(7, 6);
  for (dynkern::SamplingMode mode : {dynkern::SamplingMode::Uniform, dynkern::SamplingMode::Trajectory}) {
    StateSampling s;
    s.mode = mode;
    SimulationOptions o;
    o.friction = true;
    o.normalize = true;
    o.noise = 0.05;
    dynkern::set_num_threads(1);
    const auto one = dynkern::simulate(robot, 10007, 11, s, o);
    dynkern::set_num_threads(2);
    const auto two = dynkern::simulate(robot, 10007, 11, s, o);
    dynkern::set_num_threads(0);
    EXPECT_EQ(one.data.X, two.data.X);
    EXPECT_EQ(one.data.tau, two.data.tau);
    EXPECT_EQ(one.clean_tau, two.clean_tau);
    EXPECT_EQ(one.torque_scale, two.torque_scale);
  }
}

TEST(Simulate, TestSetReusesTheTrainingSetsStoredScale) {
  RobotModel robot = dynkern::random_robot(3, 7);
  SimulationOptions o;
  o.normalize = true;
  o.friction = true;
  const auto train = dynkern::simulate(robot, 3000, 1, {}, o);
  robot.set_torque_scale(train.torque_scale, o.friction);
  const auto test = dynkern::simulate(robot, 3000, 2, {}, o);
  EXPECT_TRUE(test.scale_from_robot);
  EXPECT_EQ(test.torque_scale, train.torque_scale);
  EXPECT_NE(test.data.X, train.data.X);
  // The test torques are the raw ones divided by the training scale (so not
  // necessarily within [−1, 1]).
  SimulationOptions raw;
  raw.friction = true;
  RobotModel unscaled = robot;
  unscaled.set_torque_scale({}, std::nullopt);
  const auto test_raw = dynkern::simulate(unscaled, 3000, 2, {}, raw);
  for (int i = 0; i < 3; ++i) {
    for (dynkern::Index s = 0; s < 3000; ++s) {
      ASSERT_EQ(test.clean_tau(s, i), test_raw.clean_tau(s, i) / train.torque_scale[static_cast<std::size_t>(i)]);
    }
  }
  // A scale recorded with friction does not normalise frictionless torques.
  SimulationOptions no_friction = o;
  no_friction.friction = false;
  EXPECT_THROW(dynkern::simulate(robot, 10, 2, {}, no_friction), dynkern::InvalidArgument);
  // A scale with unknown provenance is used as it is.
  robot.set_torque_scale(train.torque_scale, std::nullopt);
  EXPECT_EQ(dynkern::simulate(robot, 10, 2, {}, no_friction).torque_scale, train.torque_scale);
}

TEST(Simulate, SingleSampleAndInvalidInput) {
  const RobotModel robot = dynkern::random_robot(2, 8);
  SimulationOptions o;
  o.normalize = true;
  const auto one = dynkern::simulate(robot, 1, 3, {}, o);
  EXPECT_EQ(one.data.size(), 1);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(std::abs(one.clean_tau(0, i)), 1.0);
  EXPECT_THROW(dynkern::simulate(robot, 0, 3, {}, o), std::invalid_argument);
  o.noise = -0.1;
  EXPECT_THROW(dynkern::simulate(robot, 5, 3, {}, o), std::invalid_argument);
  o.noise = std::nan("");
  EXPECT_THROW(dynkern::simulate(robot, 5, 3, {}, o), std::invalid_argument);
  EXPECT_THROW(dynkern::simulate(RobotModel(), 5, 3, {}, {}), std::invalid_argument);
}

}  // namespace
