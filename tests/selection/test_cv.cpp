// Cross-validation: planted problems, per-output choice, and agreement with refitting each fold by hand.
#include <gtest/gtest.h>

#include <limits>

#include <Eigen/Dense>
#include <cmath>
#include <nlohmann/json.hpp>

#include "dynkern/core/random.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/selection/cv.hpp"
#include "dynkern/selection/folds.hpp"
#include "dynkern/solvers/exact.hpp"

namespace dynkern {
namespace {

Matrix uniform_inputs(Index n, int dof, std::uint64_t seed) {
  Rng rng(seed);
  Matrix X(n, 3 * dof);
  for (Index i = 0; i < n; ++i) {
    for (int j = 0; j < dof; ++j) {
      X(i, j) = rng.uniform(-M_PI, M_PI);
      X(i, dof + j) = rng.uniform(-2, 2);
      X(i, 2 * dof + j) = rng.uniform(-4, 4);
    }
  }
  return X;
}

// A sample of the Gaussian process with the rbf kernel of width σ, plus noise of variance λ.
Vector planted(const Matrix& X, double sigma, double lambda, std::uint64_t seed) {
  const Index n = X.rows();
  Matrix K(n, n);
  for (Index i = 0; i < n; ++i) {
    for (Index j = 0; j < n; ++j) K(i, j) = std::exp(-(X.row(i) - X.row(j)).squaredNorm() / (2 * sigma));
  }
  K.diagonal().array() += 1e-8;
  const Matrix L = K.llt().matrixL();
  Rng rng(seed);
  Vector z(n), e(n);
  for (Index i = 0; i < n; ++i) z[i] = rng.normal();
  for (Index i = 0; i < n; ++i) e[i] = rng.normal();
  return L * z + std::sqrt(lambda) * e;
}

TEST(CrossValidation, FindsThePlantedParametersPerOutput) {
  const Matrix X = uniform_inputs(500, 1, 1);
  Matrix Y(500, 2);
  Y.col(0) = planted(X, 0.5, 1e-2, 2);   // rough function
  Y.col(1) = planted(X, 20.0, 1e-4, 3);  // smooth function, little noise
  CvOptions o;
  o.kernel = KernelType::Rbf;
  o.grid.sigma = {0.02, 0.5, 20.0, 500.0};
  o.grid.lambda = {1e-6, 1e-4, 1e-2, 1.0};
  o.seed = 5;
  const CvResult r = cross_validate(X, Y, o);
  ASSERT_EQ(r.best.size(), 2u);
  const auto chosen = r.chosen();
  EXPECT_EQ(chosen[0].kernel.sigma, 0.5);
  EXPECT_EQ(chosen[0].lambda, 1e-2);
  EXPECT_EQ(chosen[1].kernel.sigma, 20.0);
  EXPECT_EQ(chosen[1].lambda, 1e-4);
  EXPECT_EQ(r.candidates.size(), 16u);
}

// Validation MSE of one candidate, computed by refitting every fold with fit_exact.
Vector refit_mse(const Kernel& kernel, const Matrix& X, const Matrix& Y, const std::vector<int>& folds, int k,
                 double lambda, bool center) {
  Vector sse = Vector::Zero(Y.cols());
  for (int f = 0; f < k; ++f) {
    const auto R = fold_indices(folds, f, false);
    const auto F = fold_indices(folds, f, true);
    Matrix xr(static_cast<Index>(R.size()), X.cols()), yr(static_cast<Index>(R.size()), Y.cols());
    Matrix xf(static_cast<Index>(F.size()), X.cols()), yf(static_cast<Index>(F.size()), Y.cols());
    for (std::size_t i = 0; i < R.size(); ++i) {
      xr.row(static_cast<Index>(i)) = X.row(R[i]);
      yr.row(static_cast<Index>(i)) = Y.row(R[i]);
    }
    for (std::size_t i = 0; i < F.size(); ++i) {
      xf.row(static_cast<Index>(i)) = X.row(F[i]);
      yf.row(static_cast<Index>(i)) = Y.row(F[i]);
    }
    const Vector offset = center ? Vector(yr.colwise().mean().transpose()) : Vector::Zero(Y.cols());
    yr.rowwise() -= offset.transpose();
    const PointSet pr = kernel.prepare(xr);
    const Kernel kf = kernel.fitted_to(pr);  // mkl: the fold's own trace scale
    const ExactFit fit = fit_exact(kf, pr, yr, {lambda});
    EXPECT_EQ(fit.status, Status::Successful);
    Matrix pred = gram_cross(kf, kf.prepare(xf), pr) * fit.alpha;
    pred.rowwise() += offset.transpose();
    sse += (pred - yf).array().square().colwise().sum().matrix().transpose();
  }
  return sse / static_cast<double>(X.rows());
}

TEST(CrossValidation, EqualsRefittingEachFoldForEveryLambdaPath) {
  const int N = 2;
  const Matrix X = uniform_inputs(240, N, 11);
  Matrix Y(240, 2);
  for (Index i = 0; i < 240; ++i) {
    Y(i, 0) = std::sin(X(i, 0)) * X(i, 4) + 0.3;
    Y(i, 1) = X(i, 2) * X(i, 3) - std::cos(X(i, 1));
  }
  for (KernelType type : {KernelType::Pol, KernelType::Rbfs, KernelType::Mkl}) {
    for (auto method : {LambdaPathMethod::Pcg, LambdaPathMethod::Refactor}) {
      for (bool center : {false, true}) {
        CvOptions o;
        o.kernel = type;
        o.grid.sigma = {0.7, 3.0};
        o.grid.sigma_rbfs = {4.0};
        o.grid.delta = {0.3, 0.9};
        o.grid.lambda = {1e-6, 1e-3, 1e-1};
        o.folds = 3;
        o.seed = 9;
        o.center_targets = center;
        o.lambda_path.method = method;
        const CvResult r = cross_validate(X, Y, o);
        for (const CvCandidate& c : r.candidates) {
          const Vector ref = refit_mse(Kernel(c.kernel), X, Y, r.folds, 3, c.lambda, center);
          EXPECT_LT((c.mse - ref).norm(), 1e-7 * ref.norm())
              << to_string(type) << " " << to_string(method) << " sigma " << c.kernel.sigma << " lambda " << c.lambda;
        }
      }
    }
  }
}

TEST(CrossValidation, DefaultGridsAndValidation) {
  const Matrix X = uniform_inputs(50, 2, 3);
  const CvGrid g = CvGrid::defaults(KernelType::Rbfs, X, JointSelection(2));
  EXPECT_FALSE(g.sigma.empty());
  EXPECT_FALSE(g.lambda.empty());
  // The rbfs σ grid brackets the median heuristic ‖φ − φ'‖²/2 computed here by brute force over all pairs.
  std::vector<double> d;
  const PointSet p = RbfsKernel(2, 1.0).prepare(X);
  for (Index i = 0; i < 50; ++i)
    for (Index j = i + 1; j < 50; ++j) d.push_back(0.5 * (p.features.row(i) - p.features.row(j)).squaredNorm());
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  EXPECT_LT(g.sigma.front(), d[d.size() / 2]);
  EXPECT_GT(g.sigma.back(), d[d.size() / 2]);
  CvGrid bad = g;
  bad.sigma = {1.0, -1.0};
  EXPECT_THROW(bad.validate(KernelType::Rbfs), InvalidArgument);
  bad = g;
  bad.lambda = {};  // an empty grid takes the defaults
  EXPECT_NO_THROW(bad.validate(KernelType::Rbfs));
  bad.lambda = {-1.0};
  EXPECT_THROW(bad.validate(KernelType::Rbfs), InvalidArgument);
  CvGrid mkl = CvGrid::defaults(KernelType::Mkl, X, JointSelection(2));
  mkl.delta = {1.5};
  EXPECT_THROW(mkl.validate(KernelType::Mkl), InvalidArgument);
}

// Brute-force median heuristic over all pairs (n <= 256: the library's subsample is every sample).
double brute_median(const PointSet& p) {
  std::vector<double> d;
  for (Index i = 0; i < p.size(); ++i)
    for (Index j = i + 1; j < p.size(); ++j) d.push_back(0.5 * (p.features.row(i) - p.features.row(j)).squaredNorm());
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

TEST(CrossValidation, MedianMultiplesGrid) {
  const Matrix X = uniform_inputs(61, 2, 5);
  CvGrid g;
  g.median_multiples = {0.0625, 0.5, 2.0};
  const double s_rbfs = brute_median(RbfsKernel(2, 1.0).prepare(X));
  const double s_rbf = brute_median(RbfKernel(2, 1.0).prepare(X));
  ASSERT_NE(s_rbf, s_rbfs);  // the two maps differ, so the test tells them apart
  const CvGrid rbfs = g.with_defaults(KernelType::Rbfs, X, JointSelection(2));
  ASSERT_EQ(rbfs.sigma.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(rbfs.sigma[static_cast<std::size_t>(i)], g.median_multiples[static_cast<std::size_t>(i)] * s_rbfs);
  EXPECT_EQ(rbfs.lambda, CvGrid::defaults(KernelType::Rbfs, X, JointSelection(2)).lambda);
  const CvGrid rbf = g.with_defaults(KernelType::Rbf, X, JointSelection(2));
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(rbf.sigma[static_cast<std::size_t>(i)], g.median_multiples[static_cast<std::size_t>(i)] * s_rbf);
  // mkl: the multiples make the rbfs sigma grid; the pol sigma grid stays the default.
  const CvGrid mkl = g.with_defaults(KernelType::Mkl, X, JointSelection(2));
  const CvGrid mkl_default = CvGrid::defaults(KernelType::Mkl, X, JointSelection(2));
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(mkl.sigma_rbfs[static_cast<std::size_t>(i)], g.median_multiples[static_cast<std::size_t>(i)] * s_rbfs);
  EXPECT_EQ(mkl.sigma, mkl_default.sigma);
  // An explicit sigma grid wins over the multiples.
  CvGrid fixed = g;
  fixed.sigma = {3.0};
  EXPECT_EQ(fixed.with_defaults(KernelType::Rbfs, X, JointSelection(2)).sigma, std::vector<double>{3.0});
  // Validation: not for pol, multiples finite > 0, not with the grid they would make.
  CvGrid v = g;
  EXPECT_NO_THROW(v.validate(KernelType::Rbfs));
  EXPECT_THROW(fixed.validate(KernelType::Rbfs), InvalidArgument);
  EXPECT_THROW(v.validate(KernelType::Pol), InvalidArgument);
  v.median_multiples = {1.0, 0.0};
  EXPECT_THROW(v.validate(KernelType::Rbfs), InvalidArgument);
  v.median_multiples = {std::numeric_limits<double>::quiet_NaN()};
  EXPECT_THROW(v.validate(KernelType::Rbf), InvalidArgument);
}

TEST(CrossValidation, FitModelCvRefitsTheChoiceAndRecordsIt) {
  Dataset d;
  d.dof = 2;
  d.X = uniform_inputs(200, 2, 21);
  d.tau.resize(200, 2);
  for (Index i = 0; i < 200; ++i) {
    d.tau(i, 0) = 5 * std::sin(d.X(i, 0));
    d.tau(i, 1) = d.X(i, 2) * d.X(i, 5);
  }
  CvOptions o;
  o.kernel = KernelType::Rbfs;
  o.grid.sigma = {1.0, 10.0};
  o.grid.lambda = {1e-6, 1e-2};
  FitOptions f;
  CvResult r;
  const FitResult fr = fit_model_cv(d, o, f, &r);
  ASSERT_EQ(fr.status, Status::Successful);
  FitOptions manual;
  manual.joints = r.chosen();
  const FitResult mr = fit_model(d, manual);
  const Matrix Xt = uniform_inputs(30, 2, 22);
  EXPECT_TRUE((fr.model.predict(Xt).array() == mr.model.predict(Xt).array()).all());
  const auto info = nlohmann::json::parse(fr.model.info_json);
  ASSERT_EQ(info.at("cv").at("chosen").size(), 2u);
  EXPECT_EQ(info["cv"]["chosen"][1]["sigma"].get<double>(), manual.joints[1].kernel.sigma);
  EXPECT_EQ(info["cv"]["chosen"][1]["lambda"].get<double>(), manual.joints[1].lambda);
}

TEST(CrossValidation, SameErrorsAtOneAndTwoThreads) {
  const Matrix X = uniform_inputs(1500, 3, 31);
  const Matrix Y = X.leftCols(3).array().sin() * X.rightCols(3).array();
  CvOptions o;
  o.kernel = KernelType::Mkl;
  o.grid.sigma = {1.0};
  o.grid.sigma_rbfs = {10.0};
  o.grid.delta = {0.5};
  o.grid.lambda = {1e-6, 1e-3, 1e-1};
  set_num_threads(1);
  const CvResult one = cross_validate(X, Y, o);
  set_num_threads(2);
  const CvResult two = cross_validate(X, Y, o);
  set_num_threads(0);
  ASSERT_EQ(one.candidates.size(), two.candidates.size());
  for (std::size_t c = 0; c < one.candidates.size(); ++c) {
    EXPECT_TRUE((one.candidates[c].mse.array() == two.candidates[c].mse.array()).all()) << c;
  }
}

TEST(CrossValidation, LowRankSolversUseTheirOnePassErrors) {
  const Matrix X = uniform_inputs(400, 2, 41);
  const Matrix Y = X.leftCols(2).array().cos() * 2.0;
  CvOptions o;
  o.kernel = KernelType::Rbfs;
  o.grid.sigma = {2.0, 20.0};
  o.grid.lambda = {1e-6, 1e-2};
  o.seed = 3;
  SolverOptions so;
  so.nystrom.rank = 60;
  so.features.features = 200;
  for (SolverKind solver : {SolverKind::Nystrom, SolverKind::RandomFeatures}) {
    so.solver = solver;
    const CvResult r = cross_validate(X, Y, o, *make_solver(so));
    ASSERT_EQ(r.candidates.size(), 4u);
    for (std::size_t c = 0; c < r.candidates.size(); c += 2) {
      const Kernel k = Kernel(r.candidates[c].kernel);
      const PointSet p = k.prepare(X);
      const Matrix ref = solver == SolverKind::Nystrom
                             ? nystrom_cv_errors(k.fitted_to(p), p, Y, r.folds, o.grid.lambda, so.nystrom).mean_mse
                             : random_feature_cv_errors(k.fitted_to(p), X, Y, r.folds, o.grid.lambda, so.features).mean_mse;
      for (int l = 0; l < 2; ++l) {
        EXPECT_TRUE((r.candidates[c + static_cast<std::size_t>(l)].mse.transpose().array() == ref.row(l).array()).all());
      }
    }
  }
  // fit_model_cv refits the choice with the low-rank solver.
  Dataset d;
  d.dof = 2;
  d.X = X;
  d.tau = Y;
  FitOptions f;
  f.solver = SolverKind::Nystrom;
  f.nystrom.rank = 60;
  const FitResult fr = fit_model_cv(d, o, f);
  ASSERT_EQ(fr.status, Status::Successful);
  EXPECT_EQ(std::get<ExpansionPart>(fr.model.parts.front()).centres.rows(), 60);
}

TEST(CrossValidation, MklSigmaPairsReplaceTheProduct) {
  const Matrix X = uniform_inputs(120, 2, 51);
  const Matrix Y = X.leftCols(2).array().sin();
  CvOptions o;
  o.kernel = KernelType::Mkl;
  o.grid.sigma = {1.0, 2.0};
  o.grid.sigma_rbfs = {5.0, 9.0};
  o.grid.delta = {0.5};
  o.grid.lambda = {1e-3};
  EXPECT_EQ(cross_validate(X, Y, o).candidates.size(), 4u);  // the product
  o.grid.sigma_pairs = {{2.0, 9.0}, {1.0, 5.0}};
  const CvResult r = cross_validate(X, Y, o);
  ASSERT_EQ(r.candidates.size(), 2u);
  EXPECT_EQ(r.candidates[0].kernel.sigma, 1.0);  // ordered by the pol σ
  EXPECT_EQ(r.candidates[0].kernel.sigma_rbfs, 5.0);
  EXPECT_EQ(r.candidates[1].kernel.sigma, 2.0);
  EXPECT_EQ(r.candidates[1].kernel.sigma_rbfs, 9.0);
  // The pair's errors equal those of the same pair in the product search.
  CvOptions single = o;
  single.grid.sigma_pairs.clear();
  single.grid.sigma = {2.0};
  single.grid.sigma_rbfs = {9.0};
  EXPECT_TRUE((cross_validate(X, Y, single).candidates[0].mse.array() == r.candidates[1].mse.array()).all());
}

TEST(CrossValidation, AllCandidatesFailingIsAnError) {
  Matrix X = uniform_inputs(30, 1, 4);
  X.row(3) = X.row(4);  // duplicates: K singular, λ = 0 fails in every fold containing both
  X.row(5) = X.row(4);
  CvOptions o;
  o.kernel = KernelType::Rbf;
  o.grid.sigma = {1.0};
  o.grid.lambda = {0.0};
  o.folds = 2;
  EXPECT_THROW(cross_validate(X, Vector::Ones(30), o), std::runtime_error);
}

}  // namespace
}  // namespace dynkern
