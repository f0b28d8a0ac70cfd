// Nyström KRR against exact KRR, the dense Nyström formula, refitting each
// fold, and itself at other thread counts and block sizes.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <functional>
#include <numeric>

#include "core/symmetric_eigen.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/solvers/exact.hpp"
#include "dynkern/solvers/nystrom.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

using namespace testing;  // support/random_data.hpp: naive kernels, random inputs, smooth targets

std::vector<Index> all_indices(Index n) {
  std::vector<Index> v(static_cast<std::size_t>(n));
  std::iota(v.begin(), v.end(), Index{0});
  return v;
}

// Exact KRR predictions from a dense solve with naive kernels (the reference).
template <class F>
Matrix exact_predictions(const Matrix& X, const Matrix& Y, const Matrix& T, double lambda, F k) {
  const Matrix K = naive_gram(X, X, k);
  const Matrix alpha = (K + lambda * Matrix::Identity(X.rows(), X.rows())).ldlt().solve(Y);
  return naive_gram(T, X, k) * alpha;
}

double rel(const Matrix& a, const Matrix& b) { return (a - b).norm() / b.norm(); }

TEST(Nystrom, AllPointsAsCentresEqualsExactKrr) {
  const int N = 2;
  const Index n = 300;  // not a multiple of the tile or block sizes
  const Matrix X = random_inputs(n, N, 11);
  const Matrix Y = smooth_targets(X, N);
  const Matrix T = random_inputs(57, N, 12);
  const double lambda = 1e-3;
  struct Case {
    Kernel kernel;
    std::function<double(const Vector&, const Vector&)> k;
  };
  const std::vector<Case> cases = {
      {RbfKernel(N, 4.0), [](const Vector& a, const Vector& b) { return naive_rbf(a, b, 4.0); }},
      {RbfsKernel(N, 2.0), [](const Vector& a, const Vector& b) { return naive_rbfs(a, b, N, 2.0); }},
      {PolKernel(N, 1.5), [](const Vector& a, const Vector& b) { return naive_pol(a, b, N, 1.5); }},
  };
  for (const Case& c : cases) {
    const PointSet train = c.kernel.prepare(X);
    NystromOptions opt;
    opt.block_rows = 64;
    const NystromFit fit = fit_nystrom_with_centres(c.kernel, train, Y, {lambda}, all_indices(n), opt);
    ASSERT_EQ(fit.status, Status::Successful) << c.kernel.describe() << ": " << fit.message;
    const Matrix pred = naive_gram(T, X, c.k) * fit.alpha;
    const Matrix ref = exact_predictions(X, Y, T, lambda, c.k);
    EXPECT_LT(rel(pred, ref), 1e-6) << c.kernel.describe() << " jitter " << fit.jitter;
  }
}

TEST(Nystrom, DuplicatePointsNeedJitterAndStillMatchExact) {
  const int N = 2;
  Matrix X = random_inputs(120, N, 21);
  X.bottomRows(40) = X.topRows(40);  // 40 exact duplicates
  const Matrix Y = smooth_targets(X, N);
  const RbfsKernel kernel(N, 2.0);
  const NystromFit fit = fit_nystrom_with_centres(kernel, kernel.prepare(X), Y, {1e-3}, all_indices(120));
  ASSERT_EQ(fit.status, Status::Successful) << fit.message;
  EXPECT_GT(fit.jitter, 0.0);  // K_mm is exactly singular
  EXPECT_LT(fit.jitter, 1e-9);
  auto k = [](const Vector& a, const Vector& b) { return naive_rbfs(a, b, 2, 2.0); };
  const Matrix T = random_inputs(30, N, 22);
  EXPECT_LT(rel(naive_gram(T, X, k) * fit.alpha, exact_predictions(X, Y, T, 1e-3, k)), 1e-6);
}

TEST(Nystrom, StreamedEqualsDenseFormulaAtAnyBlockSize) {
  const int N = 3;
  const Index n = 517;
  const Matrix X = random_inputs(n, N, 31);
  const Matrix Y = smooth_targets(X, N);
  const double sigma = 6.0;
  const RbfKernel kernel(N, sigma);
  const PointSet train = kernel.prepare(X);
  std::vector<Index> centres;
  for (Index i = 0; i < n; i += 13) centres.push_back(i);  // 40 centres
  const std::vector<double> lambda = {1e-2, 1e-1, 1e-2};
  auto k = [&](const Vector& a, const Vector& b) { return naive_rbf(a, b, sigma); };
  Matrix C(static_cast<Index>(centres.size()), 3 * N);
  for (std::size_t c = 0; c < centres.size(); ++c) C.row(static_cast<Index>(c)) = X.row(centres[c]);
  const Matrix Knm = naive_gram(X, C, k);
  const Matrix Kmm = naive_gram(C, C, k);
  struct Case {
    Index block;
    NystromFormulation formulation;
  };
  const std::vector<Case> cases = {{1, NystromFormulation::Whitened},   {37, NystromFormulation::Whitened},
                                   {0, NystromFormulation::Whitened},   {100000, NystromFormulation::Whitened},
                                   {37, NystromFormulation::Normal},    {0, NystromFormulation::Normal},
                                   {0, NystromFormulation::Auto}};
  for (const Case& c : cases) {
    const Index block = c.block;
    NystromOptions opt;
    opt.block_rows = block;
    opt.formulation = c.formulation;
    const NystromFit fit = fit_nystrom_with_centres(kernel, train, Y, lambda, centres, opt);
    ASSERT_EQ(fit.status, Status::Successful) << fit.message;
    EXPECT_EQ(fit.jitter, 0.0);
    EXPECT_NE(fit.formulation, NystromFormulation::Auto);  // resolved
    if (c.formulation != NystromFormulation::Auto) {
      EXPECT_EQ(fit.formulation, c.formulation);
    }
    for (Index j = 0; j < 3; ++j) {
      // The textbook (squared) normal equations, fine at this conditioning.
      const Matrix A = Knm.transpose() * Knm + lambda[static_cast<std::size_t>(j)] * Kmm;
      const Vector ref = A.fullPivLu().solve(Knm.transpose() * Y.col(j));
      EXPECT_LT((Knm * fit.alpha.col(j) - Knm * ref).norm(), 1e-8 * (Knm * ref).norm()) << "block " << block << " " << to_string(c.formulation);
    }
  }
}

TEST(Nystrom, AutoFormulationFollowsTheConditionOfKmm) {
  // Narrow rbf: K_mm ≈ I (normal form); wide rbf: K_mm nearly singular (whitened).
  const int N = 2;
  const Matrix X = random_inputs(400, N, 51);
  const Matrix Y = smooth_targets(X, N);
  std::vector<Index> centres;
  for (Index i = 0; i < 400; i += 4) centres.push_back(i);
  struct Case {
    double sigma;
    NystromFormulation expected;
  };
  for (const Case& c : {Case{0.05, NystromFormulation::Normal}, Case{50.0, NystromFormulation::Whitened}}) {
    const RbfKernel kernel(N, c.sigma);
    const NystromFit fit = fit_nystrom_with_centres(kernel, kernel.prepare(X), Y, {1e-3}, centres);
    ASSERT_EQ(fit.status, Status::Successful) << fit.message;
    const Matrix xc = X(centres, Eigen::all);
    const Matrix kmm = naive_gram(xc, xc, [&](const Vector& a, const Vector& b) { return naive_rbf(a, b, c.sigma); });
    const Vector e =
        dynkern::detail::symmetric_eigen<Matrix>(kmm + fit.jitter * Matrix::Identity(kmm.rows(), kmm.rows())).values;
    const double kappa = e.maxCoeff() / e.minCoeff();
    // The planted cases are far from the threshold on either side.
    if (c.expected == NystromFormulation::Normal) {
      ASSERT_LT(kappa * static_cast<double>(centres.size()), kNystromNormalMaxCondition) << c.sigma;
    } else {
      ASSERT_GT(kappa, 2.0 * kNystromNormalMaxCondition) << c.sigma;
    }
    EXPECT_EQ(fit.formulation, c.expected) << "sigma " << c.sigma << " kappa " << kappa;
    EXPECT_GE(fit.condition_estimate, 0.5 * kappa);
    if (c.expected == NystromFormulation::Normal) {
      // The same K_mm with a λ below the normal form's rounding bound
      // (u·κ·Σ k(x, x) ≈ 1e-13 here), or λ = 0: whitened.
      for (double small : {1e-14, 0.0}) {
        const NystromFit tiny = fit_nystrom_with_centres(kernel, kernel.prepare(X), Y, {small}, centres);
        EXPECT_EQ(tiny.formulation, NystromFormulation::Whitened) << "lambda " << small;
      }
    }
  }
}

TEST(Nystrom, SelectsCentresAndIsBitwiseEqualAtOneAndTwoThreads) {
  const int N = 4;
  const Index n = 2100;
  const Matrix X = random_inputs(n, N, 41);
  const Matrix Y = smooth_targets(X, N);
  const RbfsKernel kernel(N, 3.0);
  const PointSet train = kernel.prepare(X);
  for (CentreSelection method : {CentreSelection::Uniform, CentreSelection::Leverage, CentreSelection::Pivoted}) {
    NystromOptions opt;
    opt.rank = 300;
    opt.centres.method = method;
    opt.centres.seed = 5;
    opt.block_rows = 500;
    set_num_threads(1);
    const NystromFit one = fit_nystrom(kernel, train, Y, {1e-4}, opt);
    set_num_threads(2);
    const NystromFit two = fit_nystrom(kernel, train, Y, {1e-4}, opt);
    set_num_threads(0);
    ASSERT_EQ(one.status, Status::Successful) << one.message;
    ASSERT_EQ(two.status, Status::Successful);
    EXPECT_EQ(one.centres, two.centres) << to_string(method);
    ASSERT_EQ(one.alpha.rows(), 300);
    EXPECT_EQ(0, std::memcmp(one.alpha.data(), two.alpha.data(), sizeof(double) * one.alpha.size()))
        << to_string(method);
  }
}

TEST(Nystrom, CrossValidationEqualsRefittingEachFold) {
  const int N = 2;
  const Index n = 611;
  const Matrix X = random_inputs(n, N, 51);
  const Matrix Y = smooth_targets(X, N);
  const double sigma = 3.0;
  const RbfKernel kernel(N, sigma);
  const PointSet train = kernel.prepare(X);
  std::vector<int> folds(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) folds[static_cast<std::size_t>(i)] = static_cast<int>((i * 7 + i / 5) % 3);
  std::vector<Index> centres;
  for (Index i = 3; i < n; i += 12) centres.push_back(i);  // 51 centres
  const std::vector<double> lambdas = {1e-3, 1e-1, 10.0};
  NystromOptions opt;
  opt.block_rows = 100;  // blocks mix folds
  const NystromCvErrors cv = nystrom_cv_errors_with_centres(kernel, train, Y, folds, lambdas, centres, opt);
  ASSERT_EQ(cv.status, Status::Successful) << cv.message;
  ASSERT_EQ(cv.mse.size(), 3u);
  auto k = [&](const Vector& a, const Vector& b) { return naive_rbf(a, b, sigma); };
  Matrix C(static_cast<Index>(centres.size()), 3 * N);
  for (std::size_t c = 0; c < centres.size(); ++c) C.row(static_cast<Index>(c)) = X.row(centres[c]);
  const Matrix Kmm = naive_gram(C, C, k);
  Matrix mean = Matrix::Zero(3, N);
  for (int f = 0; f < 3; ++f) {
    std::vector<Index> tr, va;
    for (Index i = 0; i < n; ++i) (folds[static_cast<std::size_t>(i)] == f ? va : tr).push_back(i);
    const Matrix Xtr = X(tr, Eigen::all), Ytr = Y(tr, Eigen::all), Xva = X(va, Eigen::all), Yva = Y(va, Eigen::all);
    const Matrix Knm = naive_gram(Xtr, C, k);
    const Matrix Kvm = naive_gram(Xva, C, k);
    for (std::size_t l = 0; l < lambdas.size(); ++l) {
      const Matrix A = Knm.transpose() * Knm + lambdas[l] * Kmm;
      const Matrix alpha = A.fullPivLu().solve(Knm.transpose() * Ytr);
      const Matrix e = Kvm * alpha - Yva;
      for (int j = 0; j < N; ++j) {
        const double ref = e.col(j).squaredNorm() / static_cast<double>(va.size());
        EXPECT_NEAR(cv.mse[static_cast<std::size_t>(f)](static_cast<Index>(l), j), ref, 1e-7 * ref + 1e-14)
            << "fold " << f << " lambda " << lambdas[l] << " joint " << j;
        mean(static_cast<Index>(l), j) += ref * static_cast<double>(va.size()) / static_cast<double>(n);
      }
    }
  }
  EXPECT_LT((cv.mean_mse - mean).norm(), 1e-7 * mean.norm());
}

TEST(Nystrom, CrossValidationChecksFolds) {
  const Matrix X = random_inputs(20, 1, 61);
  const Matrix Y = smooth_targets(X, 1);
  const RbfKernel kernel(1, 1.0);
  const PointSet train = kernel.prepare(X);
  NystromOptions opt;
  opt.rank = 5;
  std::vector<int> folds(20, 0);
  EXPECT_THROW(nystrom_cv_errors(kernel, train, Y, folds, {1e-3}, opt), std::invalid_argument);  // one fold
  folds[3] = 2;                                                                                       // fold 1 empty
  EXPECT_THROW(nystrom_cv_errors(kernel, train, Y, folds, {1e-3}, opt), std::invalid_argument);
  folds[4] = 1;
  EXPECT_NO_THROW(nystrom_cv_errors(kernel, train, Y, folds, {1e-3}, opt));
  folds.pop_back();
  EXPECT_THROW(nystrom_cv_errors(kernel, train, Y, folds, {1e-3}, opt), std::invalid_argument);
}

TEST(Nystrom, SingleSampleAndInvalidInput) {
  const int N = 1;
  const Matrix X = random_inputs(1, N, 71);
  const Matrix Y = Matrix::Constant(1, 1, 0.7);
  const RbfKernel kernel(N, 1.0);
  const PointSet train = kernel.prepare(X);
  NystromOptions opt;
  opt.rank = 1;
  const NystromFit fit = fit_nystrom(kernel, train, Y, {0.5}, opt);
  ASSERT_EQ(fit.status, Status::Successful) << fit.message;
  EXPECT_NEAR(fit.alpha(0, 0), 0.7 / (1.0 + 0.5), 1e-15);  // k(x, x) = 1
  opt.rank = 2;
  EXPECT_THROW(fit_nystrom(kernel, train, Y, {0.5}, opt), std::invalid_argument);  // m > n
  opt.rank = 0;
  EXPECT_THROW(fit_nystrom(kernel, train, Y, {0.5}, opt), std::invalid_argument);
  opt.rank = 1;
  EXPECT_THROW(fit_nystrom(kernel, train, Y, {-1.0}, opt), std::invalid_argument);
  Matrix bad = Y;
  bad(0, 0) = std::nan("");
  EXPECT_THROW(fit_nystrom(kernel, train, bad, {0.5}, opt), std::invalid_argument);
  EXPECT_THROW(fit_nystrom(kernel, train, Matrix(2, 1), {0.5}, opt), std::invalid_argument);
}

TEST(Nystrom, KernelErrorMatchesDenseReference) {
  const int N = 2;
  const Matrix X = random_inputs(260, N, 81);
  const double sigma = 1.0;
  const RbfsKernel kernel(N, sigma);
  const PointSet pts = kernel.prepare(X);
  const std::vector<Index> centres = {5, 17, 40, 41, 99, 120, 200, 201, 202, 250};
  std::vector<Index> sample;
  for (Index i = 0; i < 260; i += 2) sample.push_back(i);
  auto k = [&](const Vector& a, const Vector& b) { return naive_rbfs(a, b, N, sigma); };
  const Matrix C = X(centres, Eigen::all), S = X(sample, Eigen::all);
  const Matrix Ksm = naive_gram(S, C, k), Kss = naive_gram(S, S, k), Kmm = naive_gram(C, C, k);
  const double ref = (Kss - Ksm * Kmm.ldlt().solve(Ksm.transpose())).norm() / Kss.norm();
  EXPECT_NEAR(nystrom_kernel_error(kernel, pts, centres, sample), ref, 1e-10);
}

}  // namespace
}  // namespace dynkern
