// The standard-parameter layout and the pseudo-inertia, against a point
// cloud whose mass, first and second moments are summed directly.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/identification/parameters.hpp"

namespace {

using dynkern::Index;
using dynkern::Matrix;
using dynkern::MeanTerms;
using dynkern::Vector;

// A cloud of point masses: π from the definitions (I = Σ m(|r|²1 − rrᵀ)) and
// J = Σ m [r; 1][r; 1]ᵀ summed directly.
struct Cloud {
  Vector pi = Vector::Zero(10);
  Eigen::Matrix4d j = Eigen::Matrix4d::Zero();
};

Cloud cloud(std::uint64_t seed, int points) {
  dynkern::Rng rng(seed);
  Cloud c;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (int k = 0; k < points; ++k) {
    const double m = rng.uniform(0.1, 1.0);
    const Eigen::Vector3d r(rng.uniform(-0.3, 0.5), rng.uniform(-0.2, 0.2), rng.uniform(0.0, 0.4));
    c.pi(0) += m;
    c.pi.segment(1, 3) += m * r;
    inertia += m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    Eigen::Vector4d rh;
    rh << r, 1.0;
    c.j += m * rh * rh.transpose();
  }
  c.pi.segment(4, 6) << inertia(0, 0), inertia(0, 1), inertia(0, 2), inertia(1, 1), inertia(1, 2), inertia(2, 2);
  return c;
}

TEST(PseudoInertia, EqualsTheSummedSecondMomentOfAPointCloud) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Cloud c = cloud(seed, 25);
    const Matrix j = dynkern::pseudo_inertia(c.pi);
    EXPECT_LT((j - Matrix(c.j)).norm(), 1e-14 * c.j.norm());
    EXPECT_LT((dynkern::link_parameters_from_pseudo_inertia(j) - c.pi).norm(), 1e-14 * c.pi.norm());
    EXPECT_TRUE(dynkern::is_physically_consistent(c.pi));
    EXPECT_GT(dynkern::pseudo_inertia_eigenvalues(c.pi)(0), 0.0);
  }
}

TEST(PseudoInertia, PointMassIsOnTheBoundaryAndImpossibleBodiesAreNot) {
  // One point: J = m·[r;1][r;1]ᵀ, rank 1.
  const Cloud point = cloud(9, 1);
  const Vector ev = dynkern::pseudo_inertia_eigenvalues(point.pi);
  EXPECT_NEAR(ev(0), 0.0, 1e-15 * ev(3));
  EXPECT_NEAR(ev(2), 0.0, 1e-15 * ev(3));
  EXPECT_TRUE(dynkern::is_physically_consistent(point.pi, 1e-12));
  // Inertia violating the triangle inequality about the centre of mass
  // (I_zz > I_xx + I_yy) with positive mass and moments: not a body.
  Vector bad = Vector::Zero(10);
  bad << 1.0, 0, 0, 0, 0.1, 0, 0, 0.1, 0, 0.3;
  EXPECT_FALSE(dynkern::is_physically_consistent(bad));
  // A first moment too large for the mass and second moment (|h|² > m·Σ).
  Vector far = cloud(4, 10).pi;
  far(1) *= 50.0;
  EXPECT_FALSE(dynkern::is_physically_consistent(far));
  EXPECT_THROW(dynkern::pseudo_inertia(Vector::Zero(9)), std::invalid_argument);
  EXPECT_THROW(dynkern::link_parameters_from_pseudo_inertia(Matrix::Zero(3, 3)), std::invalid_argument);
}

TEST(StandardParameters, LayoutAndNames) {
  EXPECT_EQ(dynkern::parameter_count(7), 91);
  EXPECT_EQ(dynkern::standard_parameter_name(3, 0), "link1.m");
  EXPECT_EQ(dynkern::standard_parameter_name(3, 13), "link2.mcz");
  EXPECT_EQ(dynkern::standard_parameter_name(3, 29), "link3.Izz");
  EXPECT_EQ(dynkern::standard_parameter_name(3, 30), "joint1.viscous");
  EXPECT_EQ(dynkern::standard_parameter_name(3, 34), "joint2.coulomb");
  EXPECT_EQ(dynkern::standard_parameter_name(3, 38), "joint3.offset");
  EXPECT_EQ(dynkern::friction_parameter_index(3, 2, dynkern::FrictionTerm::Offset), 38);
  EXPECT_THROW(dynkern::standard_parameter_name(3, 39), std::invalid_argument);
  EXPECT_THROW(dynkern::standard_parameter_name(0, 0), std::invalid_argument);
}

TEST(MeanTerms, ParseAndColumns) {
  const MeanTerms all = MeanTerms::parse("rigid,viscous,coulomb,offset");
  EXPECT_EQ(all.columns(2).size(), 26u);
  EXPECT_EQ(all.to_string(), "rigid,viscous,coulomb,offset");
  const MeanTerms some = MeanTerms::parse("coulomb,rigid");
  EXPECT_EQ(some.to_string(), "rigid,coulomb");
  const std::vector<Index> cols = some.columns(2);
  ASSERT_EQ(cols.size(), 22u);
  EXPECT_EQ(cols[20], 21);  // joint 1 Coulomb
  EXPECT_EQ(cols[21], 24);  // joint 2 Coulomb
  for (const char* bad : {"", "rigid,", "rigid,rigid", "friction", "Rigid"}) {
    EXPECT_THROW(MeanTerms::parse(bad, "--mean-terms"), std::invalid_argument) << bad;
  }
  try {
    MeanTerms::parse("rigid,foo", "--mean-terms");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--mean-terms: expected"), std::string::npos) << e.what();
  }
}

}  // namespace
