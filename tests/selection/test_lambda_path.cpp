// The λ path against direct dense solves of each shifted system.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "dynkern/core/threads.hpp"
#include "dynkern/solvers/lambda_path.hpp"

namespace dynkern {
namespace {

// A kernel-like SPD-semidefinite matrix: Gaussian Gram of random points.
Matrix gram(Index n, double width, unsigned seed) {
  Matrix p(n, 4);
  unsigned long long s = seed;
  for (Index i = 0; i < p.size(); ++i) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    p.data()[i] = static_cast<double>(s >> 11) * 0x1.0p-53 * 4 - 2;
  }
  Matrix k(n, n);
  for (Index i = 0; i < n; ++i) {
    for (Index j = 0; j < n; ++j) k(i, j) = std::exp(-(p.row(i) - p.row(j)).squaredNorm() / (2 * width));
  }
  return k;
}

void expect_matches_direct(const Matrix& k, const Matrix& b, const std::vector<double>& lambdas,
                           const LambdaPathOptions& o, double tol) {
  LambdaPathStats stats;
  const auto sols = solve_lambda_path(k, b, lambdas, o, &stats);
  ASSERT_EQ(sols.size(), lambdas.size());
  for (std::size_t i = 0; i < lambdas.size(); ++i) {
    ASSERT_EQ(sols[i].status, Status::Successful) << "lambda " << lambdas[i];
    EXPECT_EQ(sols[i].lambda, lambdas[i]);
    const Matrix a = k + lambdas[i] * Matrix::Identity(k.rows(), k.rows());
    const Matrix ref = a.ldlt().solve(b);
    // Compare what CV uses: predictions a·x (the residual is the measure of a solve's accuracy).
    EXPECT_LT((k * (sols[i].x - ref)).norm(), tol * (k * ref).norm()) << "lambda " << lambdas[i];
  }
}

TEST(LambdaPath, PcgAndRefactorAgreeWithDirectSolves) {
  const Matrix k = gram(300, 2.0, 1);
  const Matrix b = Matrix::NullaryExpr(300, 3, [](Index i, Index j) { return std::sin(0.1 * static_cast<double>(i) * (j + 1)); });
  const std::vector<double> lambdas = {1e-2, 1e-4, 1.0, 1e-3, 1e-1};
  for (auto method : {LambdaPathMethod::Pcg, LambdaPathMethod::Refactor}) {
    LambdaPathOptions o;
    o.method = method;
    expect_matches_direct(k, b, lambdas, o, 1e-8);
  }
}

TEST(LambdaPath, PcgSavesFactorizationsWhenTheSpectrumAllows) {
  // Eigenvalues far above every λ: the preconditioned systems are near identity.
  Matrix k = gram(200, 50.0, 2);
  k.diagonal().array() += 10.0;
  const Matrix b = Matrix::Ones(200, 2);
  LambdaPathOptions o;
  LambdaPathStats stats;
  const auto sols = solve_lambda_path(k, b, {1e-6, 1e-5, 1e-4, 1e-3}, o, &stats);
  EXPECT_EQ(stats.factorizations, 1);
  EXPECT_EQ(stats.cg_solves, 3);
  expect_matches_direct(k, b, {1e-6, 1e-5, 1e-4, 1e-3}, o, 1e-9);
}

TEST(LambdaPath, SingularSystemsAreReportedNotSolved) {
  Matrix k = gram(100, 1.0, 3);
  k.row(5) = k.row(6);
  k.col(5) = k.col(6);  // duplicate sample: K is singular
  const Matrix b = Matrix::Ones(100, 1);
  for (auto method : {LambdaPathMethod::Pcg, LambdaPathMethod::Refactor}) {
    LambdaPathOptions o;
    o.method = method;
    const auto sols = solve_lambda_path(k, b, {0.0, 1e-3}, o);
    EXPECT_NE(sols[0].status, Status::Successful);
    EXPECT_EQ(sols[0].x.size(), 0);
    EXPECT_EQ(sols[1].status, Status::Successful);
  }
}

TEST(LambdaPath, SameResultsAtOneAndTwoThreads) {
  // Large enough that OpenBLAS would split a thin product over threads.
  const Matrix k = gram(2000, 3.0, 4);
  const Matrix b = Matrix::NullaryExpr(2000, 7, [](Index i, Index j) { return std::cos(0.05 * static_cast<double>(i + 3 * j)); });
  set_num_threads(1);
  const auto one = solve_lambda_path(k, b, {1e-1, 1e-3, 1e-5});
  set_num_threads(2);
  const auto two = solve_lambda_path(k, b, {1e-1, 1e-3, 1e-5});
  set_num_threads(0);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE((one[static_cast<std::size_t>(i)].x.array() == two[static_cast<std::size_t>(i)].x.array()).all());
}

TEST(LambdaPath, RejectsBadArguments) {
  const Matrix k = Matrix::Identity(4, 4);
  EXPECT_THROW(solve_lambda_path(k, Matrix::Ones(3, 1), {1.0}), InvalidArgument);
  EXPECT_THROW(solve_lambda_path(k, Matrix::Ones(4, 1), {-1.0}), InvalidArgument);
  EXPECT_THROW(solve_lambda_path(Matrix::Identity(4, 3), Matrix::Ones(4, 1), {1.0}), InvalidArgument);
  LambdaPathOptions o;
  o.tolerance = 0;
  EXPECT_THROW(solve_lambda_path(k, Matrix::Ones(4, 1), {1.0}, o), InvalidArgument);
}

}  // namespace
}  // namespace dynkern
