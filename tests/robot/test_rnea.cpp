// Recursive Newton–Euler against closed forms, an independent Euler–Lagrange
// computation and KDL's ChainIdSolver_RNE.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/symmetric_eigen.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/rnea.hpp"
#include "robot/random_chain.hpp"
#include "robot/reference_dynamics.hpp"

namespace {

using dynkern::test::random_vector;
constexpr auto tau_of = dynkern::test::rnea_of;
using dynkern::LinkParameters;
using dynkern::RneaWorkspace;
using dynkern::RobotModel;
using Eigen::VectorXd;

constexpr double kG = 9.81;

Eigen::Matrix3d symmetric_inertia(double xx, double yy, double zz, double xy, double xz, double yz) {
  Eigen::Matrix3d i;
  i << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return i;
}

TEST(Rnea, OneLinkPendulumClosedForm) {
  // Link of length L turning about z_0, COM at distance r from the axis (and
  // off the plane of motion), gravity along −y of the base:
  //   τ = (I_zz + m r²) q̈ + m g r cos(q + θ).
  const double L = 0.7, r = 0.3, m = 2.5, izz = 0.04, theta = 0.4;
  LinkParameters link;
  link.a = L;
  link.theta_offset = theta;
  link.mass = m;
  link.com = Eigen::Vector3d(-L + r, 0.0, 0.05);
  // Off-diagonal terms only load the bearing, never the joint torque.
  link.inertia = symmetric_inertia(0.05, 0.06, izz, 0.003, -0.004, 0.002);
  const RobotModel robot({link}, Eigen::Vector3d(0.0, -kG, 0.0));
  dynkern::Rng rng(1);
  for (int t = 0; t < 20; ++t) {
    const VectorXd q = random_vector(rng, 1, M_PI), qd = random_vector(rng, 1, 3), qdd = random_vector(rng, 1, 5);
    const double expected = (izz + m * r * r) * qdd(0) + m * kG * r * std::cos(q(0) + theta);
    EXPECT_NEAR(tau_of(robot, q, qd, qdd)(0), expected, 1e-13 * (1.0 + std::abs(expected)));
  }
}

TEST(Rnea, TwoLinkPlanarArmClosedForm) {
  // The classic planar elbow arm (Spong, Hutchinson & Vidyasagar, §7.3),
  // gravity along −y, COM distances lc1, lc2 from the joint axes.
  const double l1 = 0.6, l2 = 0.45, lc1 = 0.25, lc2 = 0.2, m1 = 3.0, m2 = 1.7, i1 = 0.11, i2 = 0.05;
  LinkParameters a, b;
  a.a = l1;
  a.mass = m1;
  a.com = Eigen::Vector3d(-l1 + lc1, 0.0, 0.02);
  a.inertia = symmetric_inertia(0.12, 0.13, i1, 0.01, 0.02, -0.01);
  b.a = l2;
  b.mass = m2;
  b.com = Eigen::Vector3d(-l2 + lc2, 0.0, -0.03);
  b.inertia = symmetric_inertia(0.06, 0.07, i2, -0.005, 0.004, 0.003);
  const RobotModel robot({a, b}, Eigen::Vector3d(0.0, -kG, 0.0));
  dynkern::Rng rng(2);
  for (int t = 0; t < 50; ++t) {
    const VectorXd q = random_vector(rng, 2, M_PI), qd = random_vector(rng, 2, 3), qdd = random_vector(rng, 2, 5);
    const double c2 = std::cos(q(1)), s2 = std::sin(q(1));
    const double m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + i1 + i2;
    const double m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
    const double m22 = m2 * lc2 * lc2 + i2;
    const double h = -m2 * l1 * lc2 * s2;
    const double g1 = (m1 * lc1 + m2 * l1) * kG * std::cos(q(0)) + m2 * lc2 * kG * std::cos(q(0) + q(1));
    const double g2 = m2 * lc2 * kG * std::cos(q(0) + q(1));
    const double t1 = m11 * qdd(0) + m12 * qdd(1) + h * qd(1) * qd(1) + 2 * h * qd(0) * qd(1) + g1;
    const double t2 = m12 * qdd(0) + m22 * qdd(1) - h * qd(0) * qd(0) + g2;
    const VectorXd tau = tau_of(robot, q, qd, qdd);
    EXPECT_NEAR(tau(0), t1, 1e-12 * (1.0 + std::abs(t1)));
    EXPECT_NEAR(tau(1), t2, 1e-12 * (1.0 + std::abs(t2)));
  }
}

// Random robots with the standard gravity and with a tilted one (so that the
// base joint's gravity torque is not zero).
class RneaRandomRobot : public ::testing::TestWithParam<int> {};

TEST_P(RneaRandomRobot, MatchesEulerLagrange) {
  const int n = GetParam();
  for (bool tilted : {false, true}) {
    dynkern::RandomRobotOptions options;
    if (tilted) options.gravity = Eigen::Vector3d(2.0, -3.0, -8.9);
    const RobotModel robot = dynkern::random_robot(n, 100 + static_cast<unsigned>(n), options);
    const dynkern::test::EulerLagrange el(robot);
    dynkern::Rng rng(7, static_cast<std::uint64_t>(n));
    for (int t = 0; t < 5; ++t) {
      const VectorXd q = random_vector(rng, n, M_PI), qd = random_vector(rng, n, 2), qdd = random_vector(rng, n, 4);
      const VectorXd expected = el.torques(q, qd, qdd);
      const VectorXd tau = tau_of(robot, q, qd, qdd);
      // Finite differences of M and V limit the reference to ~1e-10 relative.
      EXPECT_LE((tau - expected).lpNorm<Eigen::Infinity>(), 1e-8 * expected.lpNorm<Eigen::Infinity>())
          << "dof " << n << (tilted ? " tilted" : "") << "\nrnea " << tau.transpose() << "\nEL   "
          << expected.transpose();
    }
  }
}

TEST_P(RneaRandomRobot, MassMatrixIsSymmetricPositiveDefiniteAndMatchesKineticEnergy) {
  const int n = GetParam();
  const RobotModel robot = dynkern::random_robot(n, 200 + static_cast<unsigned>(n));
  const dynkern::test::EulerLagrange el(robot);
  RneaWorkspace ws(robot);
  dynkern::Rng rng(8, static_cast<std::uint64_t>(n));
  for (int t = 0; t < 10; ++t) {
    const VectorXd q = random_vector(rng, n, M_PI);
    Eigen::MatrixXd m(n, n);
    dynkern::mass_matrix(robot, ws, q, m);
    const double scale = m.lpNorm<Eigen::Infinity>();
    EXPECT_LE((m - m.transpose()).lpNorm<Eigen::Infinity>(), 1e-13 * scale);
    EXPECT_GT(dynkern::detail::symmetric_eigen<Eigen::MatrixXd>(0.5 * (m + m.transpose())).values(0), 0.0);
    EXPECT_LE((m - el.mass_matrix(q)).lpNorm<Eigen::Infinity>(), 1e-12 * scale);
  }
}

TEST_P(RneaRandomRobot, SplitsIntoMassBiasAndGravity) {
  const int n = GetParam();
  const RobotModel robot = dynkern::random_robot(n, 300 + static_cast<unsigned>(n));
  const dynkern::test::EulerLagrange el(robot);
  RneaWorkspace ws(robot);
  dynkern::Rng rng(9, static_cast<std::uint64_t>(n));
  for (int t = 0; t < 5; ++t) {
    const VectorXd q = random_vector(rng, n, M_PI), qd = random_vector(rng, n, 2), qdd = random_vector(rng, n, 4);
    Eigen::MatrixXd m(n, n);
    VectorXd bias(n), grav(n), tau(n);
    dynkern::mass_matrix(robot, ws, q, m);
    dynkern::bias_torques(robot, ws, q, qd, bias);
    dynkern::gravity_torques(robot, ws, q, grav);
    dynkern::rnea(robot, ws, q, qd, qdd, tau);
    const VectorXd sum = m * qdd + bias + grav;
    const double parts = std::max({(m * qdd).lpNorm<Eigen::Infinity>(), bias.lpNorm<Eigen::Infinity>(),
                                   grav.lpNorm<Eigen::Infinity>(), tau.lpNorm<Eigen::Infinity>()});
    // The centripetal terms cancel in the joint torque: allow rounding of O(1) N·m terms.
    EXPECT_LE((tau - sum).lpNorm<Eigen::Infinity>(), 1e-12 * parts + 1e-14);
    // Each part against its Euler–Lagrange counterpart.
    EXPECT_LE((grav - el.gravity(q)).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + grav.lpNorm<Eigen::Infinity>()));
    const VectorXd c = el.coriolis(q, qd);
    EXPECT_LE((bias - c).lpNorm<Eigen::Infinity>(), 1e-8 * (1.0 + c.lpNorm<Eigen::Infinity>()));
    // Coriolis/centrifugal torques are quadratic in q̇.
    VectorXd bias2(n);
    dynkern::bias_torques(robot, ws, q, 2.0 * qd, bias2);
    EXPECT_LE((bias2 - 4.0 * bias).lpNorm<Eigen::Infinity>(), 1e-12 * bias2.lpNorm<Eigen::Infinity>());
  }
}

TEST_P(RneaRandomRobot, MatchesKdlChainIdSolverRne) {
  const int n = GetParam();
  for (unsigned seed = 0; seed < 5; ++seed) {
    dynkern::RandomRobotOptions options;
    if (seed % 2 == 1) options.gravity = Eigen::Vector3d(-1.5, 4.0, -8.0);
    const RobotModel robot = dynkern::random_robot(n, 400 + seed, options);
    const KDL::Chain chain = dynkern::test::kdl_chain(robot);
    ASSERT_EQ(static_cast<int>(chain.getNrOfJoints()), n);
    KDL::ChainIdSolver_RNE solver(chain, dynkern::test::kdl_gravity(robot));
    KDL::JntArray kq(n), kqd(n), kqdd(n), ktau(n);
    const KDL::Wrenches f_ext(static_cast<std::size_t>(n), KDL::Wrench::Zero());
    RneaWorkspace ws(robot);
    VectorXd tau(n);
    dynkern::Rng rng(10 + seed, static_cast<std::uint64_t>(n));
    for (int t = 0; t < 50; ++t) {
      const VectorXd q = random_vector(rng, n, M_PI), qd = random_vector(rng, n, 2), qdd = random_vector(rng, n, 4);
      for (int i = 0; i < n; ++i) {
        kq(i) = q(i);
        kqd(i) = qd(i);
        kqdd(i) = qdd(i);
      }
      ASSERT_GE(solver.CartToJnt(kq, kqd, kqdd, f_ext, ktau), 0);
      dynkern::rnea(robot, ws, q, qd, qdd, tau);
      double scale = 0.0, err = 0.0;
      for (int i = 0; i < n; ++i) {
        scale = std::max(scale, std::abs(ktau(i)));
        err = std::max(err, std::abs(tau(i) - ktau(i)));
      }
      EXPECT_LE(err, 1e-9 * scale) << "dof " << n << " seed " << seed;
    }
  }
}

// The base-joint symmetry (issue "beyond the paper"): with gravity along joint
// 1's axis (z0, the default), rotating the whole arm about that axis changes no
// torque, so tau does not depend on q1 - to rounding error, on many states. With
// tilted gravity it must (the same check would otherwise pass vacuously).
TEST_P(RneaRandomRobot, TorquesDoNotDependOnQ1WhenGravityIsAlongItsAxis) {
  const int n = GetParam();
  for (bool tilted : {false, true}) {
    dynkern::RandomRobotOptions options;
    if (tilted) options.gravity = Eigen::Vector3d(2.0, -3.0, -8.9);
    const RobotModel robot = dynkern::random_robot(n, 300 + static_cast<unsigned>(n), options);
    dynkern::Rng rng(11, static_cast<std::uint64_t>(n));
    double largest_change = 0.0;
    for (int t = 0; t < 200; ++t) {
      const VectorXd q = random_vector(rng, n, M_PI), qd = random_vector(rng, n, 2), qdd = random_vector(rng, n, 4);
      VectorXd q_rotated = q;
      q_rotated(0) = random_vector(rng, 1, M_PI)(0);
      const VectorXd tau = tau_of(robot, q, qd, qdd);
      const double change = (tau_of(robot, q_rotated, qd, qdd) - tau).lpNorm<Eigen::Infinity>();
      largest_change = std::max(largest_change, change / (1.0 + tau.lpNorm<Eigen::Infinity>()));
    }
    if (tilted) {
      EXPECT_GT(largest_change, 1e-3) << "dof " << n << ": tilted gravity should make tau depend on q1";
    } else {
      EXPECT_LT(largest_change, 1e-13) << "dof " << n;
    }
  }
}

// The DH fast path against the general recursion on the same robot (its
// exact conversion into joints): every function, standard and tilted gravity.
TEST_P(RneaRandomRobot, DhFastPathAgreesWithTheGeneralChain) {
  const int n = GetParam();
  for (bool tilted : {false, true}) {
    dynkern::RandomRobotOptions options;
    if (tilted) options.gravity = Eigen::Vector3d(2.0, -3.0, -8.9);
    const RobotModel dh = dynkern::random_robot(n, 500 + static_cast<unsigned>(n), options);
    const RobotModel chain(dh.joints(), dh.gravity());
    ASSERT_TRUE(dh.is_dh());
    ASSERT_FALSE(chain.is_dh());
    RneaWorkspace ws(n);
    dynkern::Rng rng(12, static_cast<std::uint64_t>(n));
    for (int t = 0; t < 50; ++t) {
      const VectorXd q = random_vector(rng, n, M_PI), qd = random_vector(rng, n, 2), qdd = random_vector(rng, n, 4);
      VectorXd a(n), b(n);
      auto close = [&](const char* what) {
        EXPECT_LE((a - b).lpNorm<Eigen::Infinity>(), 1e-12 * (1.0 + a.lpNorm<Eigen::Infinity>())) << what << " dof " << n;
      };
      dynkern::rnea(dh, ws, q, qd, qdd, a);
      dynkern::rnea(chain, ws, q, qd, qdd, b);
      close("rnea");
      dynkern::gravity_torques(dh, ws, q, a);
      dynkern::gravity_torques(chain, ws, q, b);
      close("gravity");
      dynkern::bias_torques(dh, ws, q, qd, a);
      dynkern::bias_torques(chain, ws, q, qd, b);
      close("bias");
      Eigen::MatrixXd ma(n, n), mb(n, n);
      dynkern::mass_matrix(dh, ws, q, ma);
      dynkern::mass_matrix(chain, ws, q, mb);
      EXPECT_LE((ma - mb).lpNorm<Eigen::Infinity>(), 1e-12 * ma.lpNorm<Eigen::Infinity>());
    }
  }
}

// General chains with prismatic joints against Euler–Lagrange.
TEST_P(RneaRandomRobot, GeneralChainMatchesEulerLagrange) {
  const int n = GetParam();
  for (std::uint64_t seed : {1u, 2u}) {
    const RobotModel robot = dynkern::test::random_chain(n, 600 + seed + 10 * static_cast<unsigned>(n), true,
                                                         seed == 1 ? RobotModel::standard_gravity()
                                                                   : Eigen::Vector3d(1.0, 2.0, -9.0));
    const dynkern::test::EulerLagrange el(robot);
    RneaWorkspace ws(robot);
    dynkern::Rng rng(13, static_cast<std::uint64_t>(n));
    for (int t = 0; t < 5; ++t) {
      const VectorXd q = random_vector(rng, n, 1.0), qd = random_vector(rng, n, 2), qdd = random_vector(rng, n, 4);
      const VectorXd expected = el.torques(q, qd, qdd);
      const VectorXd tau = tau_of(robot, q, qd, qdd);
      EXPECT_LE((tau - expected).lpNorm<Eigen::Infinity>(), 1e-8 * expected.lpNorm<Eigen::Infinity>())
          << "dof " << n << "\nrnea " << tau.transpose() << "\nEL   " << expected.transpose();
      Eigen::MatrixXd m(n, n);
      dynkern::mass_matrix(robot, ws, q, m);
      EXPECT_LE((m - el.mass_matrix(q)).lpNorm<Eigen::Infinity>(), 1e-12 * m.lpNorm<Eigen::Infinity>());
      EXPECT_GT(dynkern::detail::symmetric_eigen<Eigen::MatrixXd>(0.5 * (m + m.transpose())).values(0), 0.0);
      VectorXd bias(n), grav(n);
      dynkern::bias_torques(robot, ws, q, qd, bias);
      dynkern::gravity_torques(robot, ws, q, grav);
      EXPECT_LE((m * qdd + bias + grav - tau).lpNorm<Eigen::Infinity>(), 1e-12 * (1.0 + tau.lpNorm<Eigen::Infinity>()));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Dof, RneaRandomRobot, ::testing::Range(1, 8));

TEST(Rnea, PolarArmWithAPrismaticJointClosedForm) {
  // Joint 1 turns about the vertical z axis, joint 2 slides along link 1's x
  // axis; link 2's COM at r = q2 + cx from the axis. Gravity is along the
  // axis, so it only loads the bearings:
  //   τ1 = (I1zz + m1(c1x² + c1y²) + I2zz + m2 r²) q̈1 + 2 m2 r ṙ q̇1
  //   f2 = m2 (q̈2 − r q̇1²)
  const double m1 = 2.0, m2 = 1.3, cx = 0.15, c1x = 0.05, c1y = -0.02, i1zz = 0.03, i2zz = 0.02;
  std::vector<dynkern::Joint> joints(2);
  joints[0].type = dynkern::JointType::Continuous;
  joints[0].axis = Eigen::Vector3d::UnitZ();
  joints[0].inertial.mass = m1;
  joints[0].inertial.com = Eigen::Vector3d(c1x, c1y, 0.1);
  joints[0].inertial.inertia = symmetric_inertia(0.04, 0.05, i1zz, 0.001, 0.002, -0.003);
  joints[1].type = dynkern::JointType::Prismatic;
  joints[1].origin = dynkern::Pose::from_xyz_rpy(Eigen::Vector3d(0.0, 0.0, 0.2), Eigen::Vector3d::Zero());
  joints[1].axis = Eigen::Vector3d::UnitX();
  joints[1].inertial.mass = m2;
  joints[1].inertial.com = Eigen::Vector3d(cx, 0.0, 0.0);
  joints[1].inertial.inertia = symmetric_inertia(0.01, 0.015, i2zz, 0.0, 0.0, 0.0);
  const RobotModel robot(joints, RobotModel::standard_gravity());
  dynkern::Rng rng(14);
  for (int t = 0; t < 20; ++t) {
    const VectorXd q = random_vector(rng, 2, 0.5), qd = random_vector(rng, 2, 2), qdd = random_vector(rng, 2, 4);
    const double r = q(1) + cx;
    const double t1 = (i1zz + m1 * (c1x * c1x + c1y * c1y) + i2zz + m2 * r * r) * qdd(0) + 2 * m2 * r * qd(1) * qd(0);
    const double t2 = m2 * (qdd(1) - r * qd(0) * qd(0));
    const VectorXd tau = tau_of(robot, q, qd, qdd);
    EXPECT_NEAR(tau(0), t1, 1e-13 * (1.0 + std::abs(t1)));
    EXPECT_NEAR(tau(1), t2, 1e-13 * (1.0 + std::abs(t2)));
  }
}

TEST(Rnea, VerticalPrismaticJointCarriesItsWeight) {
  // A slide along z under gravity −z: f = m (q̈ + g), whatever q and q̇.
  std::vector<dynkern::Joint> joints(1);
  joints[0].type = dynkern::JointType::Prismatic;
  joints[0].origin = dynkern::Pose::from_xyz_rpy(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d::Zero());
  joints[0].inertial.mass = 3.0;
  joints[0].inertial.com = Eigen::Vector3d(0.1, -0.1, 0.05);
  joints[0].inertial.inertia = symmetric_inertia(0.02, 0.03, 0.04, 0.001, 0.0, 0.0);
  const RobotModel robot(joints, RobotModel::standard_gravity());
  for (double qdd : {-2.0, 0.0, 1.5}) {
    VectorXd q(1), qd(1), a(1);
    q << 0.4;
    qd << -0.7;
    a << qdd;
    EXPECT_NEAR(tau_of(robot, q, qd, a)(0), 3.0 * (qdd + kG), 1e-13);
  }
}

TEST(Rnea, WorkspaceIsReusableAcrossCallsAndFunctions) {
  // Interleaving other algorithms in the same workspace changes nothing.
  const RobotModel robot = dynkern::random_robot(5, 3);
  RneaWorkspace ws(robot);
  dynkern::Rng rng(4);
  const VectorXd q = random_vector(rng, 5, M_PI), qd = random_vector(rng, 5, 2), qdd = random_vector(rng, 5, 4);
  VectorXd first(5), second(5), tmp(5);
  Eigen::MatrixXd m(5, 5);
  dynkern::rnea(robot, ws, q, qd, qdd, first);
  dynkern::mass_matrix(robot, ws, random_vector(rng, 5, 1), m);
  dynkern::gravity_torques(robot, ws, random_vector(rng, 5, 1), tmp);
  dynkern::rnea(robot, ws, q, qd, qdd, second);
  EXPECT_EQ(first, second);
}

TEST(Rnea, RejectsMismatchedSizes) {
  const RobotModel robot = dynkern::random_robot(3, 5);
  RneaWorkspace ws(robot);
  RneaWorkspace small(2);
  VectorXd v3 = VectorXd::Zero(3), v2 = VectorXd::Zero(2), tau(3);
  try {
    dynkern::rnea(robot, ws, v2, v3, v3, tau);
    FAIL() << "no exception";
  } catch (const dynkern::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "q: expected 3 entries, got 2");
  }
  EXPECT_THROW(dynkern::rnea(robot, ws, v3, v2, v3, tau), std::invalid_argument);
  EXPECT_THROW(dynkern::rnea(robot, ws, v3, v3, v2, tau), std::invalid_argument);
  EXPECT_THROW(dynkern::rnea(robot, ws, v3, v3, v3, v2), std::invalid_argument);
  EXPECT_THROW(dynkern::rnea(robot, small, v3, v3, v3, tau), std::invalid_argument);
  Eigen::MatrixXd m(3, 2);
  EXPECT_THROW(dynkern::mass_matrix(robot, ws, v3, m), std::invalid_argument);
}

TEST(Rnea, NaNInputPropagatesWithoutThrowing) {
  const RobotModel robot = dynkern::random_robot(3, 6);
  RneaWorkspace ws(robot);
  VectorXd q = VectorXd::Zero(3), tau(3);
  q(1) = std::numeric_limits<double>::quiet_NaN();
  dynkern::rnea(robot, ws, q, VectorXd::Zero(3), VectorXd::Zero(3), tau);
  // Joint 2 and everything inboard of it see the NaN.
  EXPECT_TRUE(std::isnan(tau(0)));
  EXPECT_TRUE(std::isnan(tau(1)));
}

TEST(Friction, ViscousPlusCoulombSign) {
  std::vector<LinkParameters> links(3);
  for (int i = 0; i < 3; ++i) {
    links[static_cast<std::size_t>(i)].viscous = 0.5 + i;
    links[static_cast<std::size_t>(i)].coulomb = 0.25 * (i + 1);
  }
  const RobotModel robot(links);
  VectorXd qd(3), tau = VectorXd::Constant(3, 1.0);
  qd << 2.0, 0.0, -1.5;
  dynkern::add_friction_torques(robot, qd, tau);
  EXPECT_DOUBLE_EQ(tau(0), 1.0 + 0.5 * 2.0 + 0.25);
  EXPECT_DOUBLE_EQ(tau(1), 1.0);  // sign(0) = 0
  EXPECT_DOUBLE_EQ(tau(2), 1.0 + 2.5 * -1.5 - 0.75);
}

}  // namespace
