// detail::symmetric_eigen (src/core/symmetric_eigen.hpp) for each of its
// matrix types, against the eigen-equation itself: A·V = V·diag(λ) with V
// orthonormal and λ ascending; the values alone are the same bits; a
// non-finite matrix is reported as not converged.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdlib>
#include <limits>

#include "core/symmetric_eigen.hpp"

namespace {

template <class M>
M random_symmetric(Eigen::Index n, unsigned seed) {
  std::srand(seed);
  const M b = M::Random(n, n);
  return b + b.transpose();
}

template <class M>
void expect_decomposition(Eigen::Index n) {
  const M a = random_symmetric<M>(n, 7);
  const auto eig = dynkern::detail::symmetric_eigen<M>(a);
  ASSERT_TRUE(eig.converged);
  ASSERT_EQ(eig.values.size(), n);
  const double scale = a.norm();
  EXPECT_LT((a * eig.vectors - eig.vectors * eig.values.asDiagonal()).norm(), 1e-13 * scale);
  EXPECT_LT((eig.vectors.transpose() * eig.vectors - M::Identity(n, n)).norm(), 1e-13);
  for (Eigen::Index k = 1; k < n; ++k) EXPECT_LE(eig.values(k - 1), eig.values(k));
  EXPECT_NEAR(eig.values.sum(), a.trace(), 1e-13 * scale);
  const auto values = dynkern::detail::symmetric_eigen<M>(a, false);
  EXPECT_TRUE(values.converged);
  EXPECT_EQ(values.values, eig.values);
}

TEST(SymmetricEigen, DynamicMatrix) { expect_decomposition<Eigen::MatrixXd>(9); }
TEST(SymmetricEigen, FourByFour) { expect_decomposition<Eigen::Matrix4d>(4); }
TEST(SymmetricEigen, ThreeByThree) { expect_decomposition<Eigen::Matrix3d>(3); }

TEST(SymmetricEigen, ANonFiniteMatrixDoesNotConverge) {
  Eigen::MatrixXd a = random_symmetric<Eigen::MatrixXd>(5, 3);
  a(1, 2) = a(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(dynkern::detail::symmetric_eigen<Eigen::MatrixXd>(a).converged);
}

}  // namespace
