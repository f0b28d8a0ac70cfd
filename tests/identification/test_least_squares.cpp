// Normal equations against the explicitly stacked regressor; least squares
// on the base parameters against the closed-form combinations of the planar
// arm, a Monte Carlo estimate of the standard errors, and an SVD for the
// condition number.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/identification/base_parameters.hpp"
#include "dynkern/identification/least_squares.hpp"
#include "dynkern/identification/normal_equations.hpp"
#include "identification/planar_arm.hpp"

namespace {

using dynkern::Index;
using dynkern::LeastSquaresProblem;
using dynkern::Matrix;
using dynkern::NormalEquations;
using dynkern::Vector;
using dynkern::testing::PlanarArm;

NormalEquations accumulate(const PlanarArm& arm, const Matrix& x, const Matrix& tau, Index block) {
  NormalEquations ne(2, PlanarArm::kParameters);
  for (Index s0 = 0; s0 < x.rows(); s0 += block) {
    const Index m = std::min(block, x.rows() - s0);
    ne.add(arm.stacked(x.middleRows(s0, m)), tau.middleRows(s0, m));
  }
  return ne;
}

TEST(NormalEquations, BlocksEqualTheStackedProducts) {
  const PlanarArm arm;
  const Matrix x = dynkern::testing::planar_states(37, 1);  // not a multiple of the block
  const Matrix tau = dynkern::testing::planar_torques(arm, x, dynkern::testing::random_planar_parameters(2), 0.1);
  const NormalEquations ne = accumulate(arm, x, tau, 8);
  const Matrix y = arm.stacked(x);
  ASSERT_EQ(ne.samples(), 37);
  for (int j = 0; j < 2; ++j) {
    Matrix yj(37, 26);
    for (Index s = 0; s < 37; ++s) yj.row(s) = y.row(2 * s + j);
    const Matrix g = yj.transpose() * yj;
    EXPECT_LT((ne.gram(j) - g).norm(), 1e-12 * g.norm());
    EXPECT_LT((ne.rhs().col(j) - yj.transpose() * tau.col(j)).norm(), 1e-12 * (yj.transpose() * tau.col(j)).norm());
    EXPECT_NEAR(ne.target_squares()(j), tau.col(j).squaredNorm(), 1e-12 * tau.col(j).squaredNorm());
  }
  // Weighted stacking: joint j's rows times w_j.
  const Vector w = Vector::LinSpaced(2, 0.5, 2.0);
  Matrix yw = y;
  Vector tw(74);
  for (Index s = 0; s < 37; ++s) {
    for (int j = 0; j < 2; ++j) {
      yw.row(2 * s + j) *= w(j);
      tw(2 * s + j) = w(j) * tau(s, j);
    }
  }
  const LeastSquaresProblem q = ne.stacked(w);
  EXPECT_LT((q.gram - yw.transpose() * yw).norm(), 1e-12 * q.gram.norm());
  EXPECT_LT((q.rhs - yw.transpose() * tw).norm(), 1e-12 * q.rhs.norm());
  EXPECT_NEAR(q.target_squares, tw.squaredNorm(), 1e-12 * tw.squaredNorm());
  EXPECT_EQ(q.rows, 74);
  // One block and merged halves agree with the blocked sums.
  NormalEquations halves = accumulate(arm, x.topRows(20), tau.topRows(20), 64);
  halves.add(accumulate(arm, x.bottomRows(17), tau.bottomRows(17), 5));
  EXPECT_LT((halves.stacked().gram - ne.stacked().gram).norm(), 1e-12 * q.gram.norm());
  EXPECT_NEAR(q.residual_sum_of_squares(Vector::Zero(26)), tw.squaredNorm(), 1e-12 * tw.squaredNorm());
}

TEST(NormalEquations, RejectsBadInput) {
  NormalEquations ne(2, 3);
  EXPECT_THROW(ne.add(Matrix::Ones(4, 3), Matrix::Ones(3, 2)), std::invalid_argument);
  Matrix y = Matrix::Ones(4, 3);
  y(2, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ne.add(y, Matrix::Ones(2, 2)), std::invalid_argument);
  EXPECT_THROW(ne.stacked(Vector::Constant(2, -1.0)), std::invalid_argument);
  EXPECT_THROW(NormalEquations(0, 3), std::invalid_argument);
  EXPECT_THROW(ne.add(NormalEquations(2, 4)), std::invalid_argument);
}

// Noise-free data: the least-squares base parameters are exactly the closed
// form's combinations of the true π (plus the friction entries).
TEST(BaseLeastSquares, RecoversTheIdentifiableSubspace) {
  const PlanarArm arm;
  const Vector pi = dynkern::testing::random_planar_parameters(7);
  const Matrix x = dynkern::testing::planar_states(300, 8);
  const Matrix tau = dynkern::testing::planar_torques(arm, x, pi);
  const dynkern::BaseParameters base = dynkern::find_base_parameters(arm.stacked(dynkern::testing::planar_states(100, 9)));
  const LeastSquaresProblem q = accumulate(arm, x, tau, 64).stacked().restricted(base.independent);
  const dynkern::BaseLeastSquares fit = dynkern::fit_base_least_squares(q);
  ASSERT_EQ(fit.status, dynkern::Status::Successful) << fit.message;
  // Any π with the same closed-form combinations and friction predicts the
  // same torques; so E·π̂ for π̂ = (β̂ on B, 0 on D) must reproduce them.
  Vector completed = Vector::Zero(26);
  completed(base.independent) = fit.beta;
  const Matrix m = arm.combinations();
  EXPECT_LT((m * completed - m * pi).norm(), 1e-9 * (m * pi).norm());
  EXPECT_LT((completed.tail(6) - pi.tail(6)).norm(), 1e-9 * pi.tail(6).norm());
  EXPECT_LT(fit.residual_variance, 1e-20);
}

// Standard errors σ·sqrt(diag((WᵀW)⁻¹)) against the spread of β̂ over 2000
// noise draws on fixed states, and E[σ̂²] = σ².
TEST(BaseLeastSquares, StandardErrorsMatchMonteCarlo) {
  const PlanarArm arm;
  const Vector pi = dynkern::testing::random_planar_parameters(17);
  const Matrix x = dynkern::testing::planar_states(40, 18);
  const dynkern::BaseParameters base = dynkern::find_base_parameters(arm.stacked(dynkern::testing::planar_states(100, 19)));
  const double sigma = 0.05;
  const int reps = 2000;
  const Index b = base.rank();
  Vector mean = Vector::Zero(b), second = Vector::Zero(b), predicted_se = Vector::Zero(b);
  double mean_variance = 0.0;
  const NormalEquations clean = accumulate(arm, x, dynkern::testing::planar_torques(arm, x, pi), 64);
  for (int r = 0; r < reps; ++r) {
    const Matrix tau = dynkern::testing::planar_torques(arm, x, pi, sigma, 1000 + static_cast<std::uint64_t>(r));
    const dynkern::BaseLeastSquares fit =
        dynkern::fit_base_least_squares(accumulate(arm, x, tau, 64).stacked().restricted(base.independent));
    ASSERT_EQ(fit.status, dynkern::Status::Successful);
    mean += fit.beta;
    second += fit.beta.cwiseAbs2();
    mean_variance += fit.residual_variance;
    if (r == 0) {
      // σ·sqrt(diag((WᵀW)⁻¹)) with the true σ, by an explicit inverse.
      const Matrix g = clean.stacked().restricted(base.independent).gram;
      predicted_se = sigma * g.inverse().diagonal().cwiseSqrt();
    }
  }
  mean /= reps;
  const Vector spread = (second / reps - mean.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
  for (Index i = 0; i < b; ++i) {
    EXPECT_NEAR(spread(i) / predicted_se(i), 1.0, 0.08) << "base parameter " << i;
  }
  EXPECT_NEAR(mean_variance / reps / (sigma * sigma), 1.0, 0.03);
  // And the fit's own standard errors use σ̂: close to the true-σ ones.
  const dynkern::BaseLeastSquares one = dynkern::fit_base_least_squares(
      accumulate(arm, x, dynkern::testing::planar_torques(arm, x, pi, sigma, 5), 64).stacked().restricted(base.independent));
  const double ratio = std::sqrt(one.residual_variance) / sigma;
  EXPECT_LT((one.standard_errors - ratio * predicted_se).norm(), 1e-9 * predicted_se.norm());
}

TEST(BaseLeastSquares, ConditionNumberEqualsSvd) {
  const PlanarArm arm;
  const Matrix x = dynkern::testing::planar_states(60, 21);
  const dynkern::BaseParameters base = dynkern::find_base_parameters(arm.stacked(dynkern::testing::planar_states(100, 22)));
  const Matrix w = arm.stacked(x)(Eigen::all, base.independent);
  const Matrix tau = dynkern::testing::planar_torques(arm, x, dynkern::testing::random_planar_parameters(23));
  const dynkern::BaseLeastSquares fit =
      dynkern::fit_base_least_squares(accumulate(arm, x, tau, 16).stacked().restricted(base.independent));
  const Vector sv = Eigen::JacobiSVD<Matrix>(w).singularValues();
  EXPECT_NEAR(fit.condition_number_unscaled, sv(0) / sv(sv.size() - 1), 1e-6 * fit.condition_number_unscaled);
  const Matrix we = w * w.colwise().norm().cwiseInverse().asDiagonal();
  const Vector se = Eigen::JacobiSVD<Matrix>(we).singularValues();
  EXPECT_NEAR(fit.condition_number, se(0) / se(se.size() - 1), 1e-6 * fit.condition_number);
  EXPECT_LE(fit.condition_number, fit.condition_number_unscaled * 10);
}

// Ridge towards a target: (WᵀW + μsI)β = Wᵀτ + μsβ₀ by a direct solve; the
// sandwich covariance at μ > 0.
TEST(BaseLeastSquares, RidgeTowardsATarget) {
  dynkern::Rng rng(4);
  Matrix w(30, 4);
  Vector t(30);
  for (Index i = 0; i < 30; ++i) {
    for (Index k = 0; k < 4; ++k) w(i, k) = rng.normal();
    t(i) = rng.normal();
  }
  LeastSquaresProblem q{w.transpose() * w, w.transpose() * t, t.squaredNorm(), 30};
  dynkern::BaseLeastSquaresOptions o;
  o.ridge = 0.3;
  o.ridge_target = Vector::LinSpaced(4, -1.0, 1.0);
  const dynkern::BaseLeastSquares fit = dynkern::fit_base_least_squares(q, o);
  const double mu = 0.3 * q.gram.trace() / 4;
  const Matrix a = q.gram + mu * Matrix::Identity(4, 4);
  const Vector expected = a.inverse() * (q.rhs + mu * o.ridge_target);
  EXPECT_LT((fit.beta - expected).norm(), 1e-12 * expected.norm());
  const double s2 = (t - w * expected).squaredNorm() / 26;
  const Vector se = (s2 * (a.inverse() * q.gram * a.inverse()).diagonal()).cwiseSqrt();
  EXPECT_LT((fit.standard_errors - se).norm(), 1e-10 * se.norm());
}

TEST(BaseLeastSquares, UnexcitedParameterIsAStatusAndFewRowsGiveNaNErrors) {
  Matrix w = Matrix::Zero(10, 3);
  w.col(0).setOnes();
  w.col(1) = Vector::LinSpaced(10, 0.0, 1.0);  // column 2 never excited
  const Vector t = Vector::Ones(10);
  const dynkern::BaseLeastSquares fit =
      dynkern::fit_base_least_squares({w.transpose() * w, w.transpose() * t, t.squaredNorm(), 10});
  EXPECT_EQ(fit.status, dynkern::Status::NotPositiveDefinite);
  EXPECT_NE(fit.message.find("base parameter 3"), std::string::npos) << fit.message;
  EXPECT_TRUE(std::isinf(fit.condition_number));

  const Matrix sq = Matrix::Identity(2, 2);
  const dynkern::BaseLeastSquares exact = dynkern::fit_base_least_squares({sq, Vector::Ones(2), 2.0, 2});
  ASSERT_EQ(exact.status, dynkern::Status::Successful);
  EXPECT_TRUE(std::isnan(exact.standard_errors(0)));
  EXPECT_NEAR(exact.beta(1), 1.0, 1e-15);
}

}  // namespace
