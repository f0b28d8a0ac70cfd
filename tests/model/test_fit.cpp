// Exact KRR and model fitting against direct dense solves with naively built kernels.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "dynkern/core/threads.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/solvers/exact.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

using testing::naive_gram;
using testing::naive_pol;
using testing::naive_rbf;
using testing::random_inputs;

TEST(ExactKrr, MatchesDenseSolvePerLambda) {
  const int N = 2;
  const Matrix X = random_inputs(333, N, 1);
  Matrix Y(333, 3);
  for (Index i = 0; i < 333; ++i) {
    Y(i, 0) = std::sin(X(i, 0)) * X(i, 4);
    Y(i, 1) = X(i, 2) * X(i, 3);
    Y(i, 2) = std::cos(X(i, 1));
  }
  const double sigma = 3.0;
  const RbfKernel kernel(N, sigma);
  const std::vector<double> lambda = {1e-3, 1e-1, 1e-3};  // columns 0 and 2 share a factorization
  const ExactFit fit = fit_exact(kernel, kernel.prepare(X), Y, lambda);
  ASSERT_EQ(fit.status, Status::Successful) << fit.message;
  const Matrix K = naive_gram(X, X, [&](const auto& x, const auto& y) { return naive_rbf(x, y, sigma); });
  for (Index c = 0; c < 3; ++c) {
    const Matrix A = K + lambda[static_cast<std::size_t>(c)] * Matrix::Identity(333, 333);
    const Vector ref = A.partialPivLu().solve(Y.col(c));
    EXPECT_LT((fit.alpha.col(c) - ref).norm(), 1e-9 * ref.norm()) << "column " << c;
  }
}

TEST(ExactKrr, RecoversAFunctionInTheKernelSpace) {
  // pol with N = 1 spans a 14-dimensional space (eq. 29): any combination of
  // its kernel sections is learned exactly from more samples than that.
  const int N = 1;
  const double sigma = 0.7;
  const Matrix Z = random_inputs(5, N, 7);
  const Vector c = (Vector(5) << 0.3, -1.2, 0.5, 2.0, -0.4).finished();
  auto f = [&](const Matrix& X) {
    return Vector(naive_gram(X, Z, [&](const auto& x, const auto& y) { return naive_pol(x, y, N, sigma); }) * c);
  };
  const Matrix X = random_inputs(200, N, 8);
  const Matrix Xt = random_inputs(100, N, 9);
  const PolKernel kernel(N, sigma);
  const ExactFit fit = fit_exact(kernel, kernel.prepare(X), f(X), {1e-10});
  ASSERT_EQ(fit.status, Status::Successful) << fit.message;
  const Vector pred = gram_cross(kernel, kernel.prepare(Xt), kernel.prepare(X)) * fit.alpha;
  const Vector truth = f(Xt);
  EXPECT_LT((pred - truth).norm(), 1e-8 * truth.norm());
}

TEST(ExactKrr, NotPositiveDefiniteIsAStatusWithAdvice) {
  // Duplicate samples make K singular; with λ = 0 the factorization must fail cleanly.
  const int N = 1;
  Matrix X = random_inputs(50, N, 3);
  X.row(10) = X.row(20);
  const RbfKernel kernel(N, 1.0);
  const ExactFit fit = fit_exact(kernel, kernel.prepare(X), Vector::Ones(50), {0.0});
  EXPECT_NE(fit.status, Status::Successful);
  EXPECT_NE(fit.message.find("increase lambda"), std::string::npos) << fit.message;
  EXPECT_EQ(fit.alpha.size(), 0);
  // A small ridge fixes it.
  EXPECT_EQ(fit_exact(kernel, kernel.prepare(X), Vector::Ones(50), {1e-6}).status, Status::Successful);
}

TEST(ExactKrr, RejectsInvalidArguments) {
  const RbfKernel kernel(1, 1.0);
  const PointSet p = kernel.prepare(random_inputs(10, 1, 4));
  EXPECT_THROW(fit_exact(kernel, p, Vector::Ones(10), {-1e-3}), InvalidArgument);
  EXPECT_THROW(fit_exact(kernel, p, Vector::Ones(10), {std::nan("")}), InvalidArgument);
  EXPECT_THROW(fit_exact(kernel, p, Vector::Ones(9), {1e-3}), InvalidArgument);
  EXPECT_THROW(fit_exact(kernel, p, Matrix::Ones(10, 2), {1e-3, 1e-3, 1e-3}), InvalidArgument);
  Vector y = Vector::Ones(10);
  y[3] = std::nan("");
  EXPECT_THROW(fit_exact(kernel, p, y, {1e-3}), InvalidArgument);
}

TEST(ExactKrr, SameModelAtOneAndTwoThreads) {
  const int N = 3;
  const Matrix X = random_inputs(700, N, 5);
  const Matrix Y = X.leftCols(3).array().sin();
  const MklKernel kernel(N, 0.5, 4.0, 0.3);
  const PointSet p = kernel.prepare(X);
  const Kernel k = Kernel(kernel).fitted_to(p);
  set_num_threads(1);
  const ExactFit one = fit_exact(k, p, Y, {1e-4});
  set_num_threads(2);
  const ExactFit two = fit_exact(k, p, Y, {1e-4});
  set_num_threads(0);
  ASSERT_EQ(one.status, Status::Successful);
  EXPECT_TRUE((one.alpha.array() == two.alpha.array()).all());
}

Dataset make_dataset(Index n, int N, unsigned long long seed) {
  Dataset d;
  d.dof = N;
  d.X = random_inputs(n, N, seed);
  d.tau.resize(n, N);
  for (Index i = 0; i < n; ++i) {
    for (int j = 0; j < N; ++j) d.tau(i, j) = 10 * std::sin(d.X(i, j)) + d.X(i, N + j) * d.X(i, 2 * N) + 3.0 * j;
  }
  return d;
}

TEST(FitModel, PerJointKernelsAndTraceScale) {
  const Dataset d = make_dataset(300, 2, 11);
  FitOptions options;
  KernelParams mkl;
  mkl.type = KernelType::Mkl;
  mkl.sigma = 0.4;
  mkl.sigma_rbfs = 2.0;
  mkl.delta = 0.25;
  KernelParams rbfs;
  rbfs.type = KernelType::Rbfs;
  rbfs.sigma = 2.0;
  options.joints = {{mkl, 1e-3}, {rbfs, 1e-2}};
  const FitResult r = fit_model(d, options);
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  ASSERT_EQ(r.model.parts.size(), 2u);
  // The stored trace scale is n / tr K_pol over the training set.
  double trace = 0;
  for (Index i = 0; i < 300; ++i) trace += naive_pol(d.X.row(i).transpose(), d.X.row(i).transpose(), 2, 0.4);
  EXPECT_NEAR(std::get<ExpansionPart>(r.model.parts[0]).kernel.params().trace_scale, 300 / trace, 1e-12 * 300 / trace);
  // Each joint's prediction equals a single-joint fit with its own spec.
  const Matrix Xt = random_inputs(50, 2, 12);
  const Matrix pred = r.model.predict(Xt);
  for (int j = 0; j < 2; ++j) {
    Dataset dj = d;
    FitOptions oj;
    oj.joints = {options.joints[static_cast<std::size_t>(j)], options.joints[static_cast<std::size_t>(j)]};
    const FitResult rj = fit_model(dj, oj);
    ASSERT_EQ(rj.status, Status::Successful);
    EXPECT_LT((rj.model.predict(Xt).col(j) - pred.col(j)).norm(), 1e-12 * pred.col(j).norm());
  }
}

TEST(FitModel, ScalingIsRecordedAndAppliedAtPrediction) {
  const Dataset d = make_dataset(250, 2, 13);
  FitOptions options;
  KernelParams rbf;
  rbf.type = KernelType::Rbf;
  rbf.sigma = 1.5;
  options.joints = {{rbf, 1e-3}};
  options.scale_inputs = true;
  options.standardize_targets = true;
  const FitResult r = fit_model(d, options);
  ASSERT_EQ(r.status, Status::Successful);
  // Reference: scale by hand, fit the raw model, undo the target scaling by hand.
  Vector sd(6), mean(2), tsd(2);
  for (int c = 0; c < 6; ++c) sd[c] = std::sqrt((d.X.col(c).array() - d.X.col(c).mean()).square().mean());
  for (int c = 0; c < 2; ++c) {
    mean[c] = d.tau.col(c).mean();
    tsd[c] = std::sqrt((d.tau.col(c).array() - mean[c]).square().mean());
  }
  EXPECT_LT((r.model.input.divisor - sd).norm(), 1e-12 * sd.norm());
  Dataset s = d;
  s.X = d.X.array().rowwise() / sd.transpose().array();
  s.tau = (d.tau.rowwise() - mean.transpose()).array().rowwise() / tsd.transpose().array();
  FitOptions plain;
  plain.joints = options.joints;
  const FitResult rs = fit_model(s, plain);
  const Matrix Xt = random_inputs(40, 2, 14);
  const Matrix ref = ((rs.model.predict(Xt.array().rowwise() / sd.transpose().array()).array().rowwise() *
                       tsd.transpose().array())
                          .rowwise() +
                      mean.transpose().array())
                         .matrix();
  EXPECT_LT((r.model.predict(Xt) - ref).norm(), 1e-10 * ref.norm());
  // pol/rbfs keep q in radians.
  EXPECT_EQ(InputScaling::fit(d.X, KernelType::Rbfs).divisor.head(2), Vector::Ones(2));
}

TEST(FitModel, RawPathComputesExactlyTheSpecFormula) {
  // No scaling options: predictions equal K(Xt, X)(K + λI)^{-1} τ with the naive kernel.
  const Dataset d = make_dataset(200, 2, 15);
  FitOptions options;
  KernelParams pol;
  pol.type = KernelType::Pol;
  pol.sigma = 0.8;
  options.joints = {{pol, 1e-4}};
  const FitResult r = fit_model(d, options);
  ASSERT_EQ(r.status, Status::Successful);
  auto k = [&](const auto& x, const auto& y) { return naive_pol(x, y, 2, 0.8); };
  const Matrix K = naive_gram(d.X, d.X, k);
  const Matrix Xt = random_inputs(30, 2, 16);
  const Matrix ref = naive_gram(Xt, d.X, k) * (K + 1e-4 * Matrix::Identity(200, 200)).ldlt().solve(d.tau);
  EXPECT_LT((r.model.predict(Xt) - ref).norm(), 1e-8 * ref.norm());
}

}  // namespace
}  // namespace dynkern
