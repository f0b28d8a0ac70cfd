// The rigid-body regressor against the RNEA: Y·π = rnea + friction for the
// robot's own π and for arbitrary (non-physical) π, column by column against
// N·13 unit-parameter RNEA evaluations, its block structure, the stacked raw
// overload, and the parameter vector's round trip.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/regressor.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot_json.hpp"
#include "dynkern/robot/robot_urdf.hpp"
#include "robot/random_chain.hpp"

namespace {

using dynkern::test::random_vector;
using dynkern::Index;
using dynkern::RneaWorkspace;
using dynkern::RobotModel;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// rnea + friction (and offsets) of a robot: the reference side of Y·π.
VectorXd torques(const RobotModel& robot, const VectorXd& q, const VectorXd& qd, const VectorXd& qdd,
                 double smoothing = 0.0) {
  RneaWorkspace ws(robot);
  VectorXd tau(robot.dof());
  dynkern::rnea(robot, ws, q, qd, qdd, tau);
  dynkern::add_friction_torques(robot, qd, tau, smoothing);
  return tau;
}

MatrixXd regressor_of(const RobotModel& robot, const VectorXd& q, const VectorXd& qd, const VectorXd& qdd,
                      double smoothing = 0.0) {
  RneaWorkspace ws(robot);
  MatrixXd y(robot.dof(), dynkern::parameter_count(robot.dof()));
  dynkern::RegressorOptions options;
  options.coulomb_smoothing = smoothing;
  dynkern::regressor(robot, ws, q, qd, qdd, y, options);
  return y;
}

// A random π: every entry of either sign, of the size of real parameters.
VectorXd random_parameters(dynkern::Rng& rng, int n) {
  VectorXd pi(dynkern::parameter_count(n));
  for (Index k = 0; k < pi.size(); ++k) pi(k) = rng.uniform(-2.0, 2.0);
  return pi;
}

class RegressorDof : public ::testing::TestWithParam<int> {};

TEST_P(RegressorDof, TimesParametersIsRneaPlusFriction) {
  const int n = GetParam();
  const RobotModel chain = dynkern::test::random_chain(n, 900 + static_cast<unsigned>(n), true, Eigen::Vector3d(1.0, -2.0, -9.5));
  const RobotModel dh = dynkern::random_robot(n, 910 + static_cast<unsigned>(n));
  dynkern::Rng rng(20, static_cast<std::uint64_t>(n));
  for (const RobotModel* robot : {&chain, &dh}) {
    const VectorXd pi = robot->parameters();
    for (int t = 0; t < 20; ++t) {
      const VectorXd q = random_vector(rng, n, 1.5), qd = random_vector(rng, n, 2), qdd = random_vector(rng, n, 4);
      const VectorXd expected = torques(*robot, q, qd, qdd);
      const VectorXd got = regressor_of(*robot, q, qd, qdd) * pi;
      EXPECT_LE((got - expected).lpNorm<Eigen::Infinity>(), 1e-10 * (1.0 + expected.lpNorm<Eigen::Infinity>()))
          << (robot->is_dh() ? "DH" : "chain") << " dof " << n;
    }
  }
}

TEST_P(RegressorDof, ArbitraryLumpedParametersGiveTheRneaOfTheirRobot) {
  // π need not be physical (negative masses, indefinite inertias, negative
  // friction, offsets): the RNEA of with_parameters(π) still equals Y·π.
  const int n = GetParam();
  const RobotModel base = dynkern::test::random_chain(n, 920 + static_cast<unsigned>(n));
  dynkern::Rng rng(21, static_cast<std::uint64_t>(n));
  for (int r = 0; r < 5; ++r) {
    const VectorXd pi = random_parameters(rng, n);
    const RobotModel lumped = base.with_parameters(pi);
    EXPECT_EQ(lumped.parameters(), pi);
    EXPECT_THROW(lumped.check_physical(), std::invalid_argument);
    for (double smoothing : {0.0, 0.05}) {
      const VectorXd q = random_vector(rng, n, 1.5), qd = random_vector(rng, n, 2), qdd = random_vector(rng, n, 4);
      const VectorXd expected = torques(lumped, q, qd, qdd, smoothing);
      const VectorXd got = regressor_of(base, q, qd, qdd, smoothing) * pi;
      EXPECT_LE((got - expected).lpNorm<Eigen::Infinity>(), 1e-10 * (1.0 + expected.lpNorm<Eigen::Infinity>()));
    }
  }
}

TEST_P(RegressorDof, EveryColumnIsTheTorqueOfItsUnitParameter) {
  // The N·13-evaluation definition: column k = τ of the robot whose π is e_k.
  const int n = GetParam();
  const RobotModel base = dynkern::test::random_chain(n, 930 + static_cast<unsigned>(n));
  dynkern::Rng rng(22, static_cast<std::uint64_t>(n));
  const VectorXd q = random_vector(rng, n, 1.5), qd = random_vector(rng, n, 2), qdd = random_vector(rng, n, 4);
  const MatrixXd y = regressor_of(base, q, qd, qdd);
  const Index p = dynkern::parameter_count(n);
  for (Index k = 0; k < p; ++k) {
    const VectorXd column = torques(base.with_parameters(VectorXd::Unit(p, k)), q, qd, qdd);
    EXPECT_LE((y.col(k) - column).lpNorm<Eigen::Infinity>(), 1e-12 * (1.0 + column.lpNorm<Eigen::Infinity>()))
        << "column " << k;
  }
  // Structure: link j's block is zero in rows i > j; joint j's friction only in row j.
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < i; ++j) EXPECT_TRUE(y.block(i, 10 * j, 1, 10).isZero(0.0)) << i << "," << j;
    for (int j = 0; j < n; ++j) {
      if (j != i) {
        EXPECT_TRUE(y.block(i, 10 * n + 3 * j, 1, 3).isZero(0.0));
      }
    }
    EXPECT_EQ(y(i, 10 * n + 3 * i), qd(i));
    EXPECT_EQ(y(i, 10 * n + 3 * i + 1), qd(i) > 0 ? 1.0 : -1.0);
    EXPECT_EQ(y(i, 10 * n + 3 * i + 2), 1.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Dof, RegressorDof, ::testing::Range(1, 8));

TEST(Regressor, StackedRawOverloadWritesEachSamplesRows) {
  const int n = 4, samples = 3;
  const RobotModel robot = dynkern::test::random_chain(n, 940);
  RneaWorkspace ws(robot);
  // Pre-filled with NaN: every entry of each block must be written.
  MatrixXd stacked = MatrixXd::Constant(n * samples, dynkern::parameter_count(n), std::nan(""));
  dynkern::Rng rng(23);
  std::vector<VectorXd> states;
  for (int s = 0; s < samples; ++s) {
    const VectorXd x = random_vector(rng, 3 * n, 1.5);
    states.push_back(x);
    dynkern::regressor(robot, ws, x.data(), x.data() + n, x.data() + 2 * n, stacked.data() + s * n, stacked.rows());
  }
  for (int s = 0; s < samples; ++s) {
    const VectorXd& x = states[static_cast<std::size_t>(s)];
    EXPECT_EQ(stacked.middleRows(s * n, n), regressor_of(robot, x.head(n), x.segment(n, n), x.tail(n)));
  }
}

TEST(Regressor, SmoothedCoulombColumnIsTanh) {
  const RobotModel robot = dynkern::test::random_chain(2, 950);
  VectorXd q = VectorXd::Zero(2), qd(2), qdd = VectorXd::Zero(2);
  qd << 0.01, -0.3;
  const MatrixXd y = regressor_of(robot, q, qd, qdd, 0.1);
  EXPECT_DOUBLE_EQ(y(0, 21), std::tanh(0.1));
  EXPECT_DOUBLE_EQ(y(1, 24), std::tanh(-3.0));
  qd << 0.0, 0.0;
  EXPECT_EQ(regressor_of(robot, q, qd, qdd)(0, 21), 0.0);  // sign(0) = 0
}

TEST(Regressor, RejectsBadSizesAndOptions) {
  const RobotModel robot = dynkern::test::random_chain(3, 960);
  RneaWorkspace ws(robot), small(2);
  VectorXd v3 = VectorXd::Zero(3), v2 = VectorXd::Zero(2);
  MatrixXd y(3, 39), wrong(3, 38);
  try {
    dynkern::regressor(robot, ws, v3, v3, v3, wrong);
    FAIL() << "no exception";
  } catch (const dynkern::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "y: expected 3 x 39, got 3 x 38");
  }
  EXPECT_THROW(dynkern::regressor(robot, ws, v2, v3, v3, y), std::invalid_argument);
  EXPECT_THROW(dynkern::regressor(robot, small, v3, v3, v3, y), std::invalid_argument);
  dynkern::RegressorOptions bad;
  bad.coulomb_smoothing = -1.0;
  EXPECT_THROW(dynkern::regressor(robot, ws, v3, v3, v3, y, bad), std::invalid_argument);
  EXPECT_THROW(dynkern::regressor(robot, ws, v3.data(), v3.data(), v3.data(), y.data(), 2), std::invalid_argument);
}

TEST(Parameters, LayoutOfARobot) {
  // π_i = [m, m c, I about the link origin], then [b, c, 0] per joint.
  const RobotModel robot = dynkern::test::random_chain(3, 970);
  const VectorXd pi = robot.parameters();
  ASSERT_EQ(pi.size(), 39);
  for (int i = 0; i < 3; ++i) {
    const dynkern::Inertial& in = robot.joint(i).inertial;
    const Eigen::Vector3d& c = in.com;
    const Eigen::Matrix3d io = in.inertia + in.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    const double expected[10] = {in.mass,  in.mass * c.x(), in.mass * c.y(), in.mass * c.z(), io(0, 0),
                                 io(0, 1), io(0, 2),        io(1, 1),        io(1, 2),        io(2, 2)};
    for (int k = 0; k < 10; ++k) EXPECT_NEAR(pi(10 * i + k), expected[k], 1e-15 * (1.0 + std::abs(expected[k])));
    EXPECT_EQ(pi(30 + 3 * i), robot.joint(i).viscous);
    EXPECT_EQ(pi(30 + 3 * i + 1), robot.joint(i).coulomb);
    EXPECT_EQ(pi(30 + 3 * i + 2), 0.0);
  }
}

TEST(Parameters, RobotOfItsOwnParametersHasItsInertials) {
  const RobotModel robot = dynkern::test::random_chain(4, 980);
  const RobotModel again = robot.with_parameters(robot.parameters());
  EXPECT_NO_THROW(again.check_physical());
  for (int i = 0; i < 4; ++i) {
    const dynkern::Inertial &a = robot.joint(i).inertial, &b = again.joint(i).inertial;
    EXPECT_EQ(a.mass, b.mass);
    EXPECT_LE((a.com - b.com).norm(), 1e-15);
    EXPECT_LE((a.inertia - b.inertia).lpNorm<Eigen::Infinity>(), 1e-15);
    EXPECT_EQ(robot.joint(i).origin.rotation(), again.joint(i).origin.rotation());
  }
}

TEST(Parameters, MasslessFirstMomentHasNoCentreOfMassButStillHasDynamics) {
  // Unidentifiable parameters set to 0 can leave m = 0 with h ≠ 0: no centre
  // of mass (no URDF inertial), yet the RNEA of π works.
  const RobotModel robot = dynkern::test::random_chain(2, 990);
  VectorXd pi = robot.parameters();
  pi(0) = 0.0;  // link 1: m = 0, h ≠ 0
  const RobotModel lumped = robot.with_parameters(pi);
  EXPECT_TRUE(std::isnan(lumped.joint(0).inertial.com.x()));
  // JSON holds it as its standard parameters; URDF cannot.
  EXPECT_EQ(dynkern::parse_robot_json(dynkern::robot_to_json(lumped)).parameters(), pi);
  EXPECT_THROW(dynkern::robot_to_urdf(lumped), std::invalid_argument);
  dynkern::Rng rng(24);
  const VectorXd q = random_vector(rng, 2, 1), qd = random_vector(rng, 2, 1), qdd = random_vector(rng, 2, 1);
  const VectorXd tau = torques(lumped, q, qd, qdd);
  EXPECT_TRUE(tau.allFinite());
  EXPECT_LE((regressor_of(robot, q, qd, qdd) * pi - tau).lpNorm<Eigen::Infinity>(), 1e-12 * (1.0 + tau.norm()));
  EXPECT_THROW(robot.with_parameters(VectorXd::Zero(25)), std::invalid_argument);
  pi(3) = std::nan("");
  EXPECT_THROW(robot.with_parameters(pi), std::invalid_argument);
}

}  // namespace
