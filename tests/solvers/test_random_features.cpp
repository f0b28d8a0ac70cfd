// Random and explicit feature maps against the kernels of SPEC §2 (naive
// formulas), the Monte Carlo rate, dense ridge formulas, and thread counts.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>

#include "dynkern/core/threads.hpp"
#include "dynkern/solvers/random_features.hpp"
#include "dynkern/tiles/gram.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

using namespace testing;  // support/random_data.hpp: naive kernels, random inputs, smooth targets

double estimate_error(const Kernel& kernel, const Matrix& X, const Matrix& K, Index D, std::uint64_t seed,
                      PolFeatures pol = PolFeatures::Auto) {
  RandomFeatureOptions o;
  o.features = D;
  o.seed = seed;
  o.pol = pol;
  const FeatureMap map = make_feature_map(kernel, X, o);
  const Matrix Z = evaluate_features(map, X);
  return (K - Z * Z.transpose()).norm() / K.norm();
}

// Mean error over seeds at D = d0, 4·d0, 16·d0, 64·d0; the log–log slope must be
// that of Monte Carlo, −1/2.
void expect_monte_carlo_rate(const Kernel& kernel, const Matrix& X, const Matrix& K, Index d0,
                             PolFeatures pol = PolFeatures::Auto) {
  std::vector<double> logd, loge;
  for (Index D = d0; D <= 64 * d0; D *= 4) {
    double e = 0;
    for (std::uint64_t s = 0; s < 6; ++s) e += estimate_error(kernel, X, K, D, 100 + s, pol);
    logd.push_back(std::log(static_cast<double>(D)));
    loge.push_back(std::log(e / 6));
  }
  const Eigen::Map<Vector> x(logd.data(), 4), y(loge.data(), 4);
  const double slope = ((x.array() - x.mean()) * (y.array() - y.mean())).sum() / (x.array() - x.mean()).square().sum();
  EXPECT_NEAR(slope, -0.5, 0.1) << kernel.describe();
}

TEST(RandomFeatures, FourierFeaturesAreTheDrawnCosines) {
  const int N = 2;
  const Matrix X = random_inputs(40, N, 1);
  const double sigma = 2.0;
  RandomFeatureOptions o;
  o.features = 64;
  const FeatureMap map = make_feature_map(RbfsKernel(N, sigma), X, o);
  ASSERT_EQ(map.dimension(), 64);
  const Matrix Z = evaluate_features(map, X);
  const Matrix& W = map.gaussian_frequencies;
  ASSERT_EQ(W.rows(), 4 * N);
  for (Index i = 0; i < 40; i += 3) {
    for (Index j = 0; j < 40; j += 7) {
      const Vector dphi = trig_phi(X.row(i).transpose(), N) - trig_phi(X.row(j).transpose(), N);
      double ref = 0;
      for (Index k = 0; k < 32; ++k) ref += std::cos(W.col(k).dot(dphi)) / 32;
      EXPECT_NEAR(Z.row(i).dot(Z.row(j)), ref, 1e-13);
    }
  }
  // The frequencies are N(0, I/σ) draws: sample variance ≈ 1/σ.
  RandomFeatureOptions big;
  big.features = 20000;
  const Matrix W2 = make_feature_map(RbfsKernel(N, sigma), X, big).gaussian_frequencies;
  const double var = W2.array().square().mean();
  EXPECT_NEAR(var, 1.0 / sigma, 0.02);
}

TEST(RandomFeatures, FourierErrorFallsAtTheMonteCarloRate) {
  const int N = 3;
  const Matrix X = random_inputs(150, N, 2);
  const Matrix Kr = naive_gram(X, X, [](const Vector& a, const Vector& b) { return naive_rbf(a, b, 8.0); });
  expect_monte_carlo_rate(RbfKernel(N, 8.0), X, Kr, 32);
  const Matrix Ks = naive_gram(X, X, [](const Vector& a, const Vector& b) { return naive_rbfs(a, b, 3, 3.0); });
  expect_monte_carlo_rate(RbfsKernel(N, 3.0), X, Ks, 32);
}

TEST(RandomFeatures, ExactPolMapReproducesTheKernel) {
  for (int N = 1; N <= 3; ++N) {
    const Matrix X = random_inputs(60, N, 3 + static_cast<unsigned long long>(N));
    const double sigma = 0.7 * N;
    const PolKernel kernel(N, sigma);
    const FeatureMap map = make_feature_map(kernel, X, {});
    ASSERT_TRUE(map.pol_exact);
    EXPECT_EQ(map.dimension(), pol_exact_dimension(N, N));
    const Matrix Z = evaluate_features(map, X);
    const Matrix K = naive_gram(X, X, [&](const Vector& a, const Vector& b) { return naive_pol(a, b, N, sigma); });
    EXPECT_LT((Z * Z.transpose() - K).norm(), 1e-12 * K.norm()) << "N = " << N;
  }
  EXPECT_EQ(pol_exact_dimension(3, 3), 9 * (216 + 27 + 1) + 26);  // paper eq. (29) form plus the k_σ² cross terms
  // Ignoring joint 1's angle: N = 4 with three angles.
  const Matrix X = random_inputs(30, 4, 9);
  const PolKernel kernel(4, 1.2, JointSelection(4, {1}));
  const FeatureMap map = make_feature_map(kernel, X, {});
  ASSERT_TRUE(map.pol_exact);
  const Matrix Z = evaluate_features(map, X);
  const Matrix K = gram_symmetric(kernel, kernel.prepare(X));
  EXPECT_LT((Z * Z.transpose() - K).norm(), 1e-12 * K.norm());
}

TEST(RandomFeatures, RandomPolMapIsUnbiasedAtTheMonteCarloRate) {
  const int N = 5;
  const Matrix X = random_inputs(120, N, 4);
  const double sigma = 2.0;
  const PolKernel kernel(N, sigma);
  const Matrix K = naive_gram(X, X, [&](const Vector& a, const Vector& b) { return naive_pol(a, b, N, sigma); });
  EXPECT_FALSE(make_feature_map(kernel, X, {}).pol_exact);  // 20 × (7776 + 243 + 1) + 242 features
  expect_monte_carlo_rate(kernel, X, K, 64, PolFeatures::Random);
  // Unbiased: the mean of 40 independent estimates is much closer than one.
  Matrix mean = Matrix::Zero(120, 120);
  double single = 0;
  for (std::uint64_t s = 0; s < 40; ++s) {
    RandomFeatureOptions o;
    o.features = 256;
    o.seed = s;
    const Matrix Z = evaluate_features(make_feature_map(kernel, X, o), X);
    mean += Z * Z.transpose() / 40;
    single += (Z * Z.transpose() - K).norm() / K.norm() / 40;
  }
  EXPECT_LT((mean - K).norm() / K.norm(), 2.5 * single / std::sqrt(40.0));
}

TEST(RandomFeatures, MklCombinesBothMaps) {
  const int N = 2;
  const Matrix X = random_inputs(100, N, 5);
  MklKernel base(N, 1.0, 2.0, 0.3);
  const Kernel kernel = Kernel(base).fitted_to(base.prepare(X));
  const Matrix K = gram_symmetric(kernel, kernel.prepare(X));
  const FeatureMap map = make_feature_map(kernel, X, {});
  EXPECT_TRUE(map.pol_exact);
  EXPECT_EQ(map.dimension(), pol_exact_dimension(N, N) + 1000);
  expect_monte_carlo_rate(kernel, X, K, 32);
  expect_monte_carlo_rate(kernel, X, K, 32, PolFeatures::Random);
}

TEST(RandomFeatures, StreamedFitEqualsDenseRidge) {
  const int N = 3;
  const Index n = 777;
  const Matrix X = random_inputs(n, N, 6);
  const Matrix Y = smooth_targets(X, N);
  const RbfsKernel kernel(N, 2.0);
  const std::vector<double> lambda = {1e-3, 1e-1, 1e-3};
  RandomFeatureOptions o;
  o.features = 300;
  o.seed = 9;
  const Matrix Z = evaluate_features(make_feature_map(kernel, X, o), X);
  for (Index block : {Index{5}, Index{37}, Index{0}}) {
    o.block_rows = block;
    const RandomFeatureFit fit = fit_random_features(kernel, X, Y, lambda, o);
    ASSERT_EQ(fit.status, Status::Successful) << fit.message;
    for (Index j = 0; j < N; ++j) {
      const Matrix A = Z.transpose() * Z + lambda[static_cast<std::size_t>(j)] * Matrix::Identity(300, 300);
      const Vector ref = A.llt().solve(Z.transpose() * Y.col(j));
      EXPECT_LT((fit.weights.col(j) - ref).norm(), 1e-9 * ref.norm()) << "block " << block;
    }
  }
}

TEST(RandomFeatures, FitIsBitwiseEqualAtOneAndTwoThreads) {
  const int N = 5;
  const Matrix X = random_inputs(3000, N, 7);
  const Matrix Y = smooth_targets(X, N);
  for (const Kernel& kernel : {Kernel(RbfsKernel(N, 3.0)), Kernel(PolKernel(N, 2.0)), Kernel(PolKernel(2, 1.0))}) {
    const Matrix Xk = X.leftCols(3 * kernel.dof());
    const Matrix Yk = Y.leftCols(kernel.dof());
    RandomFeatureOptions o;
    o.features = 400;
    set_num_threads(1);
    const RandomFeatureFit one = fit_random_features(kernel, Xk, Yk, {1e-4}, o);
    set_num_threads(2);
    const RandomFeatureFit two = fit_random_features(kernel, Xk, Yk, {1e-4}, o);
    set_num_threads(0);
    ASSERT_EQ(one.status, Status::Successful) << one.message;
    ASSERT_EQ(one.weights.size(), two.weights.size());
    EXPECT_EQ(0, std::memcmp(one.weights.data(), two.weights.data(), sizeof(double) * one.weights.size()))
        << kernel.describe();
  }
}

TEST(RandomFeatures, CrossValidationEqualsRefittingEachFold) {
  const int N = 2;
  const Index n = 500;
  const Matrix X = random_inputs(n, N, 8);
  const Matrix Y = smooth_targets(X, N);
  const RbfKernel kernel(N, 3.0);
  std::vector<int> folds(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) folds[static_cast<std::size_t>(i)] = static_cast<int>((i * 7 + i / 4) % 4);
  const std::vector<double> lambdas = {1e-4, 1e-2, 1.0};
  RandomFeatureOptions o;
  o.features = 120;
  o.block_rows = 64;
  const RandomFeatureCvErrors cv = random_feature_cv_errors(kernel, X, Y, folds, lambdas, o);
  ASSERT_EQ(cv.status, Status::Successful) << cv.message;
  ASSERT_EQ(cv.mse.size(), 4u);
  const Matrix Z = evaluate_features(cv.map, X);
  for (int f = 0; f < 4; ++f) {
    std::vector<Index> tr, va;
    for (Index i = 0; i < n; ++i) (folds[static_cast<std::size_t>(i)] == f ? va : tr).push_back(i);
    const Matrix Zt = Z(tr, Eigen::all), Zv = Z(va, Eigen::all), Yt = Y(tr, Eigen::all), Yv = Y(va, Eigen::all);
    for (std::size_t l = 0; l < lambdas.size(); ++l) {
      const Matrix W = (Zt.transpose() * Zt + lambdas[l] * Matrix::Identity(120, 120)).llt().solve(Zt.transpose() * Yt);
      const Matrix e = Zv * W - Yv;
      for (int j = 0; j < N; ++j) {
        const double ref = e.col(j).squaredNorm() / static_cast<double>(va.size());
        EXPECT_NEAR(cv.mse[static_cast<std::size_t>(f)](static_cast<Index>(l), j), ref, 1e-8 * ref);
      }
    }
  }
}

TEST(RandomFeatures, InvalidInputAndSmallCases) {
  const Matrix X = random_inputs(1, 1, 10);
  const Matrix Y = Matrix::Constant(1, 1, 0.25);
  const RbfKernel kernel(1, 1.0);
  RandomFeatureOptions o;
  o.features = 2;
  const RandomFeatureFit fit = fit_random_features(kernel, X, Y, {0.1}, o);
  ASSERT_EQ(fit.status, Status::Successful);
  // One sample, z(x)ᵀz(x) = 1: the prediction at x is 0.25·1/(1 + 0.1).
  EXPECT_NEAR(evaluate_features(fit.map, X).row(0).dot(fit.weights.col(0)), 0.25 / 1.1, 1e-15);
  o.features = 3;
  EXPECT_THROW(fit_random_features(kernel, X, Y, {0.1}, o), std::invalid_argument);
  o.features = 0;
  EXPECT_THROW(fit_random_features(kernel, X, Y, {0.1}, o), std::invalid_argument);
  o.features = 10;
  Matrix bad = Y;
  bad(0, 0) = std::nan("");
  EXPECT_THROW(fit_random_features(kernel, X, bad, {0.1}, o), std::invalid_argument);
  Matrix badx = X;
  badx(0, 1) = std::nan("");
  EXPECT_THROW(fit_random_features(kernel, badx, Y, {0.1}, o), std::invalid_argument);
  EXPECT_THROW(fit_random_features(kernel, X, Y, {-0.1}, o), std::invalid_argument);
  EXPECT_EQ(parse_pol_features("random"), PolFeatures::Random);
  EXPECT_THROW(parse_pol_features("sketch"), std::invalid_argument);
}

}  // namespace
}  // namespace dynkern
