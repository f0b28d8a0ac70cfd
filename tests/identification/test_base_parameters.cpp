// Base parameters against the closed form of a two-link planar arm
// (planar_arm.hpp), whose closed-form regressor is first checked against
// dynkern's recursive Newton–Euler on the same robot.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>

#include "dynkern/core/error.hpp"
#include "dynkern/identification/base_parameters.hpp"
#include "dynkern/identification/parameters.hpp"
#include "dynkern/robot/rnea.hpp"
#include "identification/planar_arm.hpp"

namespace {

using dynkern::BaseParameters;
using dynkern::Index;
using dynkern::Matrix;
using dynkern::Vector;
using dynkern::testing::PlanarArm;

// The DH robot of the planar arm with the links of π (about their frame
// origins, converted to the centroid for RobotModel) and its friction.
dynkern::RobotModel planar_robot(const PlanarArm& arm, const Vector& pi) {
  std::vector<dynkern::LinkParameters> links(2);
  for (int i = 0; i < 2; ++i) {
    const Vector p = pi.segment(10 * i, 10);
    dynkern::LinkParameters& l = links[static_cast<std::size_t>(i)];
    l.a = i == 0 ? arm.a1 : arm.a2;
    l.mass = p(0);
    l.com = Eigen::Vector3d(p(1), p(2), p(3)) / p(0);
    Eigen::Matrix3d io;
    io << p(4), p(5), p(6), p(5), p(7), p(8), p(6), p(8), p(9);
    l.inertia = io - l.mass * (l.com.squaredNorm() * Eigen::Matrix3d::Identity() - l.com * l.com.transpose());
    l.viscous = pi(20 + 3 * i);
    l.coulomb = pi(20 + 3 * i + 1);
  }
  return dynkern::RobotModel(links, Eigen::Vector3d(0, -arm.g0, 0));
}

TEST(PlanarArm, ClosedFormRegressorEqualsNewtonEuler) {
  const PlanarArm arm;
  Vector pi = dynkern::testing::random_planar_parameters(3);
  pi(22) = pi(25) = 0.0;  // the simulator has no offsets
  const dynkern::RobotModel robot = planar_robot(arm, pi);
  dynkern::RneaWorkspace ws(robot);
  const Matrix x = dynkern::testing::planar_states(50, 4);
  for (Index s = 0; s < x.rows(); ++s) {
    const Vector q = x.row(s).segment(0, 2).transpose(), qd = x.row(s).segment(2, 2).transpose(),
                 qdd = x.row(s).segment(4, 2).transpose();
    Vector tau(2);
    dynkern::rnea(robot, ws, q, qd, qdd, tau);
    dynkern::add_friction_torques(robot, qd, tau);
    const Vector closed = arm.regressor(q.data(), qd.data(), qdd.data()) * pi;
    EXPECT_LT((closed - tau).norm(), 1e-12 * (1.0 + tau.norm())) << "state " << s;
  }
}

// Y_D = Y_B·K with K = M_B⁻¹·M_D for the closed-form combination matrix M
// (rigid part) and the friction columns independent.
void expect_closed_form(const BaseParameters& base, const Matrix& m_rigid, Index rigid_rank) {
  ASSERT_EQ(base.parameters, 26);
  ASSERT_EQ(base.rank(), rigid_rank + 6);  // + viscous, Coulomb, offset of both joints
  std::vector<Index> rigid_b;
  for (Index k : base.independent) {
    if (k < 20) rigid_b.push_back(k);
  }
  for (Index k = 20; k < 26; ++k) {
    EXPECT_NE(std::find(base.independent.begin(), base.independent.end(), k), base.independent.end()) << k;
  }
  ASSERT_EQ(static_cast<Index>(rigid_b.size()), rigid_rank);
  const Matrix mb = m_rigid(Eigen::all, rigid_b);
  const Eigen::FullPivLU<Matrix> lu(mb);
  ASSERT_TRUE(lu.isInvertible()) << "the chosen columns are not independent in the closed form";
  // K's rigid rows against the closed form; friction rows zero.
  for (Index k = 0; k < static_cast<Index>(base.dependent.size()); ++k) {
    const Index dk = base.dependent[static_cast<std::size_t>(k)];
    ASSERT_LT(dk, 20);
    const Vector expected = lu.solve(m_rigid.col(dk));
    for (Index i = 0; i < base.rank(); ++i) {
      const Index bi = base.independent[static_cast<std::size_t>(i)];
      const auto at = std::find(rigid_b.begin(), rigid_b.end(), bi);
      const double want = at == rigid_b.end() ? 0.0 : expected(at - rigid_b.begin());
      EXPECT_NEAR(base.dependency(i, k), want, 1e-10 * (1.0 + std::abs(want))) << "K(" << bi << ", " << dk << ")";
    }
  }
  // β = E·π has the closed form's row space: E's rigid block equals T·M for an invertible T.
  const Matrix e = base.combination();
  Matrix both(e.rows() + m_rigid.rows(), 20);
  both << e.leftCols(20), m_rigid.leftCols(20);
  EXPECT_EQ(Eigen::FullPivLU<Matrix>(both).setThreshold(1e-10).rank(), rigid_rank);
}

TEST(BaseParameters, PlanarArmMatchesClosedForm) {
  const PlanarArm arm;
  const Matrix y = arm.stacked(dynkern::testing::planar_states(200, 11));
  const BaseParameters base = dynkern::find_base_parameters(y);
  expect_closed_form(base, arm.combinations(), 6);
  // The null space is invisible in the torques: Y·N = 0.
  EXPECT_LT((y * base.null_space()).norm(), 1e-11 * y.norm());
}

TEST(BaseParameters, PlanarArmWithoutGravityLosesTheGravityCombinations) {
  PlanarArm arm;
  arm.g0 = 0.0;
  const Matrix y = arm.stacked(dynkern::testing::planar_states(200, 12));
  // Without gravity E and F vanish from the dynamics: A, B, C, D remain.
  expect_closed_form(dynkern::find_base_parameters(y), arm.combinations().topRows(4), 4);
}

TEST(BaseParameters, DescribeNamesTheCombinations) {
  const PlanarArm arm;
  const BaseParameters base = dynkern::find_base_parameters(arm.stacked(dynkern::testing::planar_states(100, 5)));
  std::vector<std::string> names;
  for (Index k = 0; k < 26; ++k) names.push_back(dynkern::standard_parameter_name(2, k));
  const std::vector<std::string> lines = base.describe(names);
  ASSERT_EQ(static_cast<Index>(lines.size()), base.rank());
  // Every unidentifiable direction that appears in a combination appears with
  // its name; link2.Ixx (no torque at all in the plane) never does.
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  EXPECT_EQ(all.find("link2.Ixx"), std::string::npos) << all;
  EXPECT_NE(all.find("joint1.viscous"), std::string::npos) << all;
  EXPECT_EQ(lines.front().rfind("beta1 = ", 0), 0u) << lines.front();
}

TEST(BaseParameters, ZeroAndDuplicateColumns) {
  Matrix y(5, 4);
  y << 1, 0, 2, 1,  //
      2, 0, 4, -1,  //
      3, 0, 6, 0,   //
      4, 0, 8, 2,   //
      5, 0, 10, 1;
  const BaseParameters base = dynkern::find_base_parameters(y);
  ASSERT_EQ(base.rank(), 2);
  // Columns 0 and 2 are proportional: one of them is dependent with K = 2 or 1/2.
  EXPECT_NE(std::find(base.dependent.begin(), base.dependent.end(), 1), base.dependent.end());
  const Matrix e = base.combination();
  const Vector pi = Vector::LinSpaced(4, 1.0, 4.0);
  EXPECT_LT((y * pi - y(Eigen::all, base.independent) * base.base_values(pi)).norm(), 1e-12 * (y * pi).norm());
  EXPECT_LT((e * base.null_space()).norm(), 1e-15);
}

TEST(BaseParameters, AllIndependentAndSingleRow) {
  const Matrix y = Matrix::Identity(3, 3) * 2.0;
  const BaseParameters base = dynkern::find_base_parameters(y);
  EXPECT_EQ(base.rank(), 3);
  EXPECT_TRUE(base.dependent.empty());
  EXPECT_EQ(base.null_space().cols(), 0);
  const BaseParameters one = dynkern::find_base_parameters(Matrix::Constant(1, 3, 1.0));
  EXPECT_EQ(one.rank(), 1);
}

TEST(BaseParameters, RejectsBadInput) {
  EXPECT_THROW(dynkern::find_base_parameters(Matrix(0, 3)), std::invalid_argument);
  Matrix y = Matrix::Ones(3, 3);
  y(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(dynkern::find_base_parameters(y), std::invalid_argument);
  dynkern::BaseParameterOptions o;
  o.rank_tolerance = 0.0;
  EXPECT_THROW(dynkern::find_base_parameters(Matrix::Ones(3, 3), o), std::invalid_argument);
}

}  // namespace
