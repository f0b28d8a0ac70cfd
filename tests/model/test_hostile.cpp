// Numerically hostile input (issue 6 "Hardening"): duplicate samples,
// constant columns, a single sample, λ = 0, huge and tiny magnitudes. Each
// case is pinned to the outcome docs/api.md "Numerically hostile input"
// documents for it: a usable model (checked against an independent reference
// where there is one), that Status with that message, or that exception.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "dynkern/model/fit.hpp"
#include "dynkern/model/predictor.hpp"
#include "dynkern/selection/cv.hpp"
#include "dynkern/solvers/random_features.hpp"
#include "dynkern/tiles/gram.hpp"

namespace dynkern {
namespace {

// A smooth 2-joint data set (no robot needed: any function will do).
Dataset smooth_data(Index n, double phase = 0.0) {
  Dataset d;
  d.dof = 2;
  d.X = Matrix::NullaryExpr(n, 6, [&](Index i, Index j) {
    return std::sin(0.37 * static_cast<double>(i * 7 + j * 3) + phase) * (1.0 + 0.5 * static_cast<double>(j));
  });
  d.tau.resize(n, 2);
  for (Index i = 0; i < n; ++i) {
    d.tau(i, 0) = std::sin(d.X(i, 0)) + 0.3 * d.X(i, 2) * d.X(i, 3) + d.X(i, 4);
    d.tau(i, 1) = std::cos(d.X(i, 1)) - 0.2 * d.X(i, 5);
  }
  return d;
}

FitOptions options(KernelType type, double sigma, double lambda) {
  FitOptions o;
  KernelParams p;
  p.type = type;
  p.sigma = sigma;
  o.joints = {{p, lambda}};
  return o;
}

// Σ_i |α_i k(x, c_i)| (expansions) and Σ_k |w_k z_k(x)| (features) per
// sample and joint, in output units: the scale of the rounding error of any
// summation order (computed naively here, not by the model).
Matrix absolute_terms(const Model& m, const Matrix& Xt) {
  const Matrix X = m.input.apply(Xt);
  Matrix S = Matrix::Zero(Xt.rows(), m.dof);
  for (const ExpansionPart* expansion : m.parts_of<ExpansionPart>()) {
    const ExpansionPart& part = *expansion;
    const Matrix K = gram_cross(part.kernel, part.kernel.prepare(X), part.prepared);
    const Matrix T = K.cwiseAbs() * part.alpha.cwiseAbs();
    for (std::size_t c = 0; c < part.joints.size(); ++c) S.col(part.joints[c]) += T.col(static_cast<Index>(c));
  }
  for (const FeaturePart* features : m.parts_of<FeaturePart>()) {
    const FeaturePart& part = *features;
    const Matrix T = evaluate_features(part.map, X).cwiseAbs() * part.weights.cwiseAbs();
    for (std::size_t c = 0; c < part.joints.size(); ++c) S.col(part.joints[c]) += T.col(static_cast<Index>(c));
  }
  if (!m.target.empty()) S = S.array().rowwise() * m.target.scale.transpose().array();
  return S;
}

// A successful fit must predict finite values, and Predictor must agree
// with the batch path to rounding (relative to the absolute terms: an
// ill-conditioned fit has large cancelling terms).
void expect_usable(const FitResult& r, const Matrix& Xt) {
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  const Matrix P = r.model.predict(Xt);
  ASSERT_TRUE(P.allFinite());
  const Matrix S = absolute_terms(r.model, Xt);
  Predictor pred(r.model);
  Vector tau(r.model.dof);
  for (Index i = 0; i < Xt.rows(); ++i) {
    const Vector x = Xt.row(i).transpose();
    ASSERT_EQ(pred.predict(x.data(), tau.data()), Status::Successful);
    for (Index j = 0; j < r.model.dof; ++j) {
      EXPECT_LE(std::abs(tau(j) - P(i, j)), 1e-11 * (S(i, j) + std::abs(P(i, j))) + 1e-300) << i << "," << j;
    }
  }
}

// A documented non-successful outcome: exactly this status, and a message
// containing `says`.
void expect_status(const FitResult& r, Status status, const std::string& says) {
  EXPECT_EQ(r.status, status) << r.message;
  EXPECT_NE(r.message.find(says), std::string::npos) << r.message;
}

// The number of pairs of equal rows of `m`.
int equal_row_pairs(const Matrix& m) {
  int pairs = 0;
  for (Index a = 0; a < m.rows(); ++a) {
    for (Index b = 0; b < a; ++b) pairs += m.row(a) == m.row(b) ? 1 : 0;
  }
  return pairs;
}

// `d` with every sample (row) given twice, in two blocks.
Dataset every_sample_twice(const Dataset& d) {
  Dataset twice = d;
  twice.X.resize(2 * d.X.rows(), d.X.cols());
  twice.tau.resize(2 * d.tau.rows(), d.tau.cols());
  twice.X << d.X, d.X;
  twice.tau << d.tau, d.tau;
  return twice;
}

TEST(Hostile, DuplicatedSamplesEqualHalfTheRidge) {
  // Minimising Σ 2(y_i − f(x_i))² + λ‖f‖² is the unique-sample problem at λ/2.
  const Dataset once = smooth_data(40);
  const Dataset twice = every_sample_twice(once);
  const Matrix Xt = smooth_data(15, 0.5).X;
  for (KernelType t : {KernelType::Rbf, KernelType::Rbfs, KernelType::Pol}) {
    SCOPED_TRACE(to_string(t));
    const FitResult a = fit_model(twice, options(t, 2.0, 1e-2));
    const FitResult b = fit_model(once, options(t, 2.0, 5e-3));
    expect_usable(a, Xt);
    expect_usable(b, Xt);
    const Matrix pa = a.model.predict(Xt), pb = b.model.predict(Xt);
    EXPECT_LE((pa - pb).cwiseAbs().maxCoeff(), 1e-7 * (1.0 + pb.cwiseAbs().maxCoeff()));
  }
}

TEST(Hostile, DuplicatedSamplesWithoutRidge) {
  // docs/api.md: exact and random features: NotPositiveDefinite with
  // "increase lambda"; Nyström: fits, the jitter added to K_mm reported.
  const Dataset once = smooth_data(30);
  const Dataset twice = every_sample_twice(once);
  const Matrix Xt = smooth_data(10, 0.5).X;
  for (KernelType t : {KernelType::Rbf, KernelType::Rbfs, KernelType::Pol, KernelType::Mkl}) {
    SCOPED_TRACE(to_string(t));
    expect_status(fit_model(twice, options(t, 2.0, 0.0)), Status::NotPositiveDefinite, "increase lambda");  // K singular
    FitOptions ny = options(t, 2.0, 0.0);
    ny.solver = SolverKind::Nystrom;
    ny.nystrom.rank = 20;
    {
      SCOPED_TRACE("nystrom");
      const FitResult r = fit_model(twice, ny);
      expect_usable(r, Xt);
      // The 20 uniform centres include both copies of some samples, so K_mm
      // is exactly singular: its factorization needed the jitter it reports.
      const auto expansions = r.model.parts_of<ExpansionPart>();
      ASSERT_EQ(expansions.size(), 1u);
      ASSERT_GT(equal_row_pairs(expansions.front()->centres), 0);
      EXPECT_GT(r.jitter(), 0.0);
      EXPECT_TRUE(std::isfinite(r.jitter()));
    }
    FitOptions rf = options(t, 2.0, 0.0);
    rf.solver = SolverKind::RandomFeatures;
    rf.features.features = 40;  // more features than the 30 distinct samples: ZᵀZ singular
    {
      SCOPED_TRACE("rff");
      expect_status(fit_model(twice, rf), Status::NotPositiveDefinite, "increase lambda");
    }
  }
}

TEST(Hostile, ZeroRidgeOnDistinctSamplesInterpolatesOrReports) {
  // docs/api.md: interpolates the targets, or a non-successful status (the
  // Cholesky's: K numerically singular).
  const Dataset d = smooth_data(25);
  const FitResult r = fit_model(d, options(KernelType::Rbf, 3.0, 0.0));
  if (r.status == Status::Successful) {
    // λ = 0 interpolates the training targets.
    const Matrix P = r.model.predict(d.X);
    ASSERT_TRUE(P.allFinite());
    EXPECT_LE((P - d.tau).cwiseAbs().maxCoeff(), 1e-3);
  } else {
    expect_status(r, Status::NotPositiveDefinite, "increase lambda");
  }
  EXPECT_THROW(fit_model(d, options(KernelType::Rbf, 3.0, -1e-3)), InvalidArgument);
  EXPECT_THROW(fit_model(d, options(KernelType::Rbf, 3.0, std::numeric_limits<double>::quiet_NaN())), InvalidArgument);
}

TEST(Hostile, ConstantInputColumnIsHarmless) {
  // rbf depends on differences only: moving a constant column changes nothing.
  Dataset d = smooth_data(40);
  Matrix Xt = smooth_data(12, 0.5).X;
  d.X.col(3).setConstant(0.75);
  Xt.col(3).setConstant(0.75);
  Dataset moved = d;
  Matrix Xt_moved = Xt;
  moved.X.col(3).setConstant(-2.0);
  Xt_moved.col(3).setConstant(-2.0);
  FitOptions o = options(KernelType::Rbf, 2.0, 1e-3);
  o.scale_inputs = true;
  o.standardize_targets = true;
  const FitResult a = fit_model(d, o);
  const FitResult b = fit_model(moved, o);
  expect_usable(a, Xt);
  expect_usable(b, Xt_moved);
  EXPECT_EQ(a.model.input.divisor(3), 1.0);  // no division by a zero deviation
  EXPECT_LE((a.model.predict(Xt) - b.model.predict(Xt_moved)).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(Hostile, ConstantTargetIsPredictedExactly) {
  Dataset d = smooth_data(30);
  d.tau.col(1).setConstant(4.25);
  FitOptions o = options(KernelType::Rbfs, 2.0, 1e-3);
  o.standardize_targets = true;
  const FitResult r = fit_model(d, o);
  const Matrix Xt = smooth_data(9, 0.5).X;
  expect_usable(r, Xt);
  EXPECT_EQ(r.model.target.scale(1), 1.0);
  const Matrix P = r.model.predict(Xt);
  for (Index i = 0; i < P.rows(); ++i) EXPECT_EQ(P(i, 1), 4.25);  // α = 0: exactly the offset
}

TEST(Hostile, SingleSample) {
  // One sample: α = y / (k(x, x) + λ), and rbf has k(x, x) = 1.
  const Dataset d = smooth_data(1);
  const double lambda = 0.25;
  const FitResult r = fit_model(d, options(KernelType::Rbf, 2.0, lambda));
  expect_usable(r, d.X);
  const Matrix P = r.model.predict(d.X);
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(P(0, j), d.tau(0, j) / (1.0 + lambda), 1e-14);
  // With both scalings the single sample is standardised to 0 (scales 1).
  FitOptions o = options(KernelType::Rbfs, 2.0, lambda);
  o.scale_inputs = true;
  o.standardize_targets = true;
  const FitResult s = fit_model(d, o);
  expect_usable(s, d.X);
  EXPECT_LE((s.model.predict(d.X) - d.tau).cwiseAbs().maxCoeff(), 1e-14);
  // Cross-validation cannot split one sample into folds.
  CvOptions cv;
  cv.kernel = KernelType::Rbf;
  cv.folds = 3;
  EXPECT_THROW(fit_model_cv(d, cv, FitOptions{}), InvalidArgument);
  // Nyström with more centres than samples is refused, naming the rank; with
  // the one sample as its centre K̃ = K, so it is exact KRR: y/(1 + λ).
  FitOptions ny = options(KernelType::Rbf, 2.0, lambda);
  ny.solver = SolverKind::Nystrom;
  ny.nystrom.rank = 5;
  try {
    fit_model(d, ny);
    ADD_FAILURE() << "rank 5 > n = 1 was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("rank: expected <= n = 1"), std::string::npos) << e.what();
  }
  ny.nystrom.rank = 1;
  const FitResult n1 = fit_model(d, ny);
  expect_usable(n1, d.X);
  const Matrix Pn = n1.model.predict(d.X);
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(Pn(0, j), d.tau(0, j) / (1.0 + lambda), 1e-14);
}

TEST(Hostile, NonFiniteTrainingDataIsRefused) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Dataset d = smooth_data(20);
    d.X(5, 2) = bad;
    EXPECT_THROW(fit_model(d, options(KernelType::Rbfs, 2.0, 1e-3)), InvalidArgument);
    d = smooth_data(20);
    d.tau(7, 1) = bad;
    EXPECT_THROW(fit_model(d, options(KernelType::Rbfs, 2.0, 1e-3)), InvalidArgument);
  }
}

TEST(Hostile, HugeMagnitudesAreAStatusOrFinite) {
  // docs/api.md: Status::NumericalIssue ("the kernel matrix has non-finite
  // entries") or a fit with finite predictions — nothing else.
  const auto expect_documented = [](const FitResult& r, const Matrix& Xt) {
    if (r.status == Status::Successful) {
      expect_usable(r, Xt);
    } else {
      expect_status(r, Status::NumericalIssue, "the kernel matrix has non-finite entries");
    }
  };
  const Matrix Xt = smooth_data(10, 0.5).X;
  for (double mag : {1e100, 1e150, 1e200, 1e300}) {
    for (KernelType t : {KernelType::Pol, KernelType::Rbf, KernelType::Rbfs, KernelType::Mkl}) {
      SCOPED_TRACE(std::string(to_string(t)) + " " + std::to_string(mag));
      Dataset d = smooth_data(20);
      d.X.rightCols(4) *= mag;  // huge velocities and accelerations
      for (bool scaled : {false, true}) {
        FitOptions o = options(t, 2.0, 1e-3);
        o.scale_inputs = scaled;
        o.standardize_targets = scaled;
        Matrix Xh = Xt;
        Xh.rightCols(4) *= mag;
        expect_documented(fit_model(d, o), Xh);
      }
      Dataset big = smooth_data(20);
      big.tau *= mag;  // huge torques
      for (bool scaled : {false, true}) {
        FitOptions o = options(t, 2.0, 1e-3);
        o.standardize_targets = scaled;
        expect_documented(fit_model(big, o), Xt);
      }
    }
  }
}

TEST(Hostile, TinyMagnitudesFit) {
  // docs/api.md: inputs and targets of magnitude 1e-300 fit, with and without the scalings.
  const Matrix Xt = smooth_data(10, 0.5).X * 1e-300;
  for (KernelType t : {KernelType::Pol, KernelType::Rbf, KernelType::Rbfs, KernelType::Mkl}) {
    SCOPED_TRACE(to_string(t));
    Dataset d = smooth_data(20);
    d.X *= 1e-300;
    d.tau *= 1e-300;
    FitOptions o = options(t, 2.0, 1e-3);
    o.scale_inputs = true;
    o.standardize_targets = true;
    expect_usable(fit_model(d, o), Xt);
    expect_usable(fit_model(d, options(t, 2.0, 1e-3)), Xt);
  }
}

TEST(Hostile, PredictorRefusesNonFiniteAndOverflowingInput) {
  FitOptions o = options(KernelType::Pol, 1.0, 1e-3);
  const FitResult r = fit_model(smooth_data(20), o);
  ASSERT_EQ(r.status, Status::Successful);
  Predictor pred(r.model);
  double tau[2] = {-7.0, -7.0};
  double x[6] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    x[3] = bad;
    EXPECT_EQ(pred.predict(x, tau), Status::InvalidInput);
  }
  Matrix X = Matrix::Constant(3, 6, 0.25);
  X(1, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(r.model.predict(X), InvalidArgument);  // the batch path refuses, names row 2
  x[3] = 1e200;  // pol: (1 + x·c)^p overflows
  EXPECT_EQ(pred.predict(x, tau), Status::NumericalIssue);
  EXPECT_EQ(tau[0], -7.0);  // not written
  EXPECT_EQ(tau[1], -7.0);
}

}  // namespace
}  // namespace dynkern
