// Random robots: determinism, parameter ranges, physical feasibility, friction.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/symmetric_eigen.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot_json.hpp"

namespace {

using dynkern::RandomRobotOptions;
using dynkern::RobotModel;

TEST(RandomRobot, DependsOnlyOnSeedAndDof) {
  const std::string a = dynkern::robot_to_json(dynkern::random_robot(5, 42));
  const std::string b = dynkern::robot_to_json(dynkern::random_robot(5, 42));
  EXPECT_EQ(a, b);
  EXPECT_NE(a, dynkern::robot_to_json(dynkern::random_robot(5, 43)));
  // Different N: unrelated robots, not prefixes of one another.
  EXPECT_NE(dynkern::random_robot(4, 42).link(0).a, dynkern::random_robot(5, 42).link(0).a);
}

TEST(RandomRobot, ParametersLieInTheirRangesAndArePhysical) {
  const RandomRobotOptions o;
  int links = 0;
  double sum_offdiag = 0.0, sum_abs_offdiag = 0.0;
  for (unsigned seed = 0; seed < 60; ++seed) {
    const RobotModel robot = dynkern::random_robot(7, seed, o);
    EXPECT_EQ(robot.gravity(), Eigen::Vector3d(0, 0, -9.81));
    for (const dynkern::LinkParameters& l : robot.links()) {
      ++links;
      EXPECT_GE(l.a, o.a.lo);
      EXPECT_LT(l.a, o.a.hi);
      EXPECT_GE(l.alpha, o.alpha.lo);
      EXPECT_LT(l.alpha, o.alpha.hi);
      EXPECT_GE(l.d, o.d.lo);
      EXPECT_LT(l.d, o.d.hi);
      EXPECT_GE(l.theta_offset, o.theta_offset.lo);
      EXPECT_LT(l.theta_offset, o.theta_offset.hi);
      EXPECT_GE(l.mass, o.mass.lo);
      EXPECT_LT(l.mass, o.mass.hi);
      // COM inside the box spanned by origin i−1 (at −p* in frame i) and
      // origin i, widened by the margin.
      const double p[3] = {l.a, l.d * std::sin(l.alpha), l.d * std::cos(l.alpha)};
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(l.com(k), std::min(-p[k], 0.0) - o.com_margin - 1e-15);
        EXPECT_LE(l.com(k), std::max(-p[k], 0.0) + o.com_margin + 1e-15);
      }
      // Inertia: exactly symmetric, positive definite, triangle inequality,
      // and principal moments Σ_j + Σ_k with Σ = m·s², s in the spread range.
      EXPECT_EQ(l.inertia, l.inertia.transpose());
      const Eigen::Vector3d pm = dynkern::detail::symmetric_eigen<Eigen::Matrix3d>(l.inertia).values;
      EXPECT_GT(pm(0), 0.0);
      EXPECT_LE(pm(2), pm(0) + pm(1));
      const double lo = 2.0 * l.mass * o.spread.lo * o.spread.lo, hi = 2.0 * l.mass * o.spread.hi * o.spread.hi;
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(pm(k), lo * (1 - 1e-12));
        EXPECT_LE(pm(k), hi * (1 + 1e-12));
      }
      const double trace = l.inertia.trace();
      sum_offdiag += l.inertia(0, 1) / trace;
      sum_abs_offdiag += std::abs(l.inertia(0, 1)) / trace;
      EXPECT_GT(l.viscous, 0.0);
      EXPECT_GT(l.coulomb, 0.0);
    }
  }
  // Random principal axes: off-diagonal terms are common but average out.
  EXPECT_GT(sum_abs_offdiag / links, 0.01);
  EXPECT_LT(std::abs(sum_offdiag / links), 0.01);
}

// The largest |τ_i| of the rigid-body torques over many independent states.
std::vector<double> torque_peaks(const RobotModel& robot, int states) {
  const int n = robot.dof();
  dynkern::RneaWorkspace ws(robot);
  dynkern::Rng rng(99);
  std::vector<double> q(n), qd(n), qdd(n), tau(n), peak(n, 0.0);
  for (int s = 0; s < states; ++s) {
    for (int i = 0; i < n; ++i) {
      q[i] = rng.uniform(-M_PI, M_PI);
      qd[i] = rng.uniform(-2, 2);
      qdd[i] = rng.uniform(-4, 4);
    }
    dynkern::rnea(robot, ws, q.data(), qd.data(), qdd.data(), tau.data());
    for (int i = 0; i < n; ++i) peak[i] = std::max(peak[i], std::abs(tau[i]));
  }
  return peak;
}

TEST(RandomRobot, RelativeFrictionScalesWithEachJointsTorques) {
  const RandomRobotOptions o;
  for (int n : {1, 3, 7}) {
    for (unsigned seed = 0; seed < 4; ++seed) {
      const RobotModel robot = dynkern::random_robot(n, seed, o);
      const std::vector<double> peak = torque_peaks(robot, 20000);
      for (int i = 0; i < n; ++i) {
        const dynkern::LinkParameters& l = robot.link(i);
        // c = γ·τ_ref and b·2 rad/s = β·τ_ref, τ_ref a probe maximum: at most
        // the true peak, and well above half of it for 256 probes.
        EXPECT_LE(l.coulomb, o.coulomb.hi * peak[i]) << "N " << n << " joint " << i + 1;
        EXPECT_GE(l.coulomb, o.coulomb.lo * 0.5 * peak[i]) << "N " << n << " joint " << i + 1;
        EXPECT_LE(2.0 * l.viscous, o.viscous.hi * peak[i]);
        EXPECT_GE(2.0 * l.viscous, o.viscous.lo * 0.5 * peak[i]);
      }
    }
  }
}

TEST(RandomRobot, AbsoluteFrictionUsesTheRangesAsCoefficients) {
  RandomRobotOptions o;
  o.friction_scaling = dynkern::FrictionScaling::Absolute;
  o.viscous = {0.2, 0.3};
  o.coulomb = {1.0, 1.5};
  const RobotModel robot = dynkern::random_robot(6, 5, o);
  for (const auto& l : robot.links()) {
    EXPECT_GE(l.viscous, 0.2);
    EXPECT_LT(l.viscous, 0.3);
    EXPECT_GE(l.coulomb, 1.0);
    EXPECT_LT(l.coulomb, 1.5);
  }
  // Friction scaling does not change the rigid-body parameters.
  const RobotModel relative = dynkern::random_robot(6, 5);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(robot.link(i).mass, relative.link(i).mass);
    EXPECT_EQ(robot.link(i).inertia, relative.link(i).inertia);
  }
}

TEST(RandomRobot, FixedParametersByPointRanges) {
  RandomRobotOptions o;
  o.alpha = {0.0, 0.0};
  o.d = {0.0, 0.0};
  o.gravity = Eigen::Vector3d(0, -9.81, 0);
  const RobotModel robot = dynkern::random_robot(3, 1, o);
  for (const auto& l : robot.links()) {
    EXPECT_EQ(l.alpha, 0.0);
    EXPECT_EQ(l.d, 0.0);
  }
  EXPECT_EQ(robot.gravity(), Eigen::Vector3d(0, -9.81, 0));
}

TEST(RandomRobot, RejectsInvalidOptions) {
  EXPECT_THROW(dynkern::random_robot(0, 1), std::invalid_argument);
  auto expect_message = [](RandomRobotOptions o, const std::string& start) {
    try {
      dynkern::random_robot(2, 1, o);
      ADD_FAILURE() << "no exception for " << start;
    } catch (const dynkern::InvalidArgument& e) {
      EXPECT_EQ(std::string(e.what()).substr(0, start.size()), start) << e.what();
    }
  };
  RandomRobotOptions o;
  o.mass = {0.0, 1.0};
  expect_message(o, "mass: expected a range of values > 0");
  o = {};
  o.a = {0.5, 0.1};
  expect_message(o, "a: expected lo <= hi, got 0.5,0.1");
  o = {};
  o.spread = {-0.1, 0.1};
  expect_message(o, "spread: expected a range of values > 0");
  o = {};
  o.com_margin = -1;
  expect_message(o, "com_margin: expected a finite value >= 0");
  o = {};
  o.coulomb = {-1, 1};
  expect_message(o, "coulomb: expected a range of values >= 0");
  o = {};
  o.d = {0.0, std::nan("")};
  expect_message(o, "d: expected finite bounds");
}

}  // namespace
