// Centre selection against a naive greedy pivoted Cholesky on the dense
// kernel matrix, dense ridge leverage scores, and its own nesting/seeding.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <set>

#include "dynkern/core/threads.hpp"
#include "dynkern/solvers/centres.hpp"
#include "dynkern/solvers/nystrom.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

using testing::naive_gram;
using testing::naive_rbf;
using testing::random_inputs;

// Textbook greedy pivoted Cholesky on the full matrix (one pivot at a time).
std::vector<Index> naive_pivoted(const Matrix& K, Index m) {
  const Index n = K.rows();
  Vector d = K.diagonal();
  Matrix L = Matrix::Zero(n, m);
  std::vector<Index> piv;
  std::vector<bool> used(static_cast<std::size_t>(n), false);
  for (Index k = 0; k < m; ++k) {
    Index p = -1;
    for (Index i = 0; i < n; ++i) {
      if (!used[static_cast<std::size_t>(i)] && (p < 0 || d[i] > d[p])) p = i;
    }
    if (d[p] <= 1e-14 * K.diagonal().maxCoeff()) break;
    const Vector col = K.col(p) - L.leftCols(k) * L.row(p).head(k).transpose();
    L.col(k) = col / std::sqrt(d[p]);
    d -= L.col(k).cwiseAbs2();
    used[static_cast<std::size_t>(p)] = true;
    piv.push_back(p);
  }
  return piv;
}

bool distinct_in_range(const std::vector<Index>& v, Index n) {
  std::set<Index> s(v.begin(), v.end());
  return s.size() == v.size() && *s.begin() >= 0 && *s.rbegin() < n;
}

TEST(Centres, UniformIsDistinctNestedAndSeeded) {
  const std::vector<Index> a = uniform_centres(1000, 50, 3);
  const std::vector<Index> b = uniform_centres(1000, 400, 3);
  EXPECT_TRUE(distinct_in_range(a, 1000));
  EXPECT_TRUE(distinct_in_range(b, 1000));
  EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
  EXPECT_NE(a, uniform_centres(1000, 50, 4));
  const std::vector<Index> all = uniform_centres(7, 7, 1);
  EXPECT_TRUE(distinct_in_range(all, 7));
  EXPECT_THROW(uniform_centres(7, 8, 1), std::invalid_argument);
  EXPECT_THROW(uniform_centres(7, 0, 1), std::invalid_argument);
}

TEST(Centres, PivotedMatchesNaiveGreedyAndIsNested) {
  const int N = 2;
  const Index n = 700;  // more than one candidate set and panel
  const Matrix X = random_inputs(n, N, 7);
  const double sigma = 0.8;
  const RbfKernel kernel(N, sigma);
  const Matrix K = naive_gram(X, X, [&](const Vector& a, const Vector& b) { return naive_rbf(a, b, sigma); });
  const std::vector<Index> ref = naive_pivoted(K, 150);
  const PointSet pts = kernel.prepare(X);
  const std::vector<Index> got = pivoted_cholesky_centres(kernel, pts, 150, 0);
  EXPECT_EQ(got, ref);
  const std::vector<Index> small = pivoted_cholesky_centres(kernel, pts, 37, 0);
  ASSERT_EQ(small.size(), 37u);
  EXPECT_TRUE(std::equal(small.begin(), small.end(), got.begin()));
}

TEST(Centres, PivotedKernelErrorFallsMonotonically) {
  const int N = 3;
  const Matrix X = random_inputs(600, N, 8);
  const RbfsKernel kernel(N, 2.0);
  const PointSet pts = kernel.prepare(X);
  const std::vector<Index> piv = pivoted_cholesky_centres(kernel, pts, 160, 0);
  std::vector<Index> sample(600);
  for (Index i = 0; i < 600; ++i) sample[static_cast<std::size_t>(i)] = i;
  double previous = 1.0;
  for (Index m : {1, 2, 5, 10, 20, 40, 80, 160}) {
    const std::vector<Index> c(piv.begin(), piv.begin() + m);
    const double e = nystrom_kernel_error(kernel, pts, c, sample);
    EXPECT_LT(e, previous) << "m = " << m;
    previous = e;
  }
}

TEST(Centres, PivotedStopsAtTheNumericalRank) {
  // pol with N = 1 lives in a space of dimension <= 22 (SPEC §2).
  const Matrix X = random_inputs(300, 1, 9);
  const PolKernel kernel(1, 1.0);
  const PointSet pts = kernel.prepare(X);
  const std::vector<Index> piv = pivoted_cholesky_centres(kernel, pts, 60, 0);
  EXPECT_LE(piv.size(), 22u);
  EXPECT_GE(piv.size(), 5u);
  EXPECT_TRUE(distinct_in_range(piv, 300));
  std::vector<Index> sample(300);
  for (Index i = 0; i < 300; ++i) sample[static_cast<std::size_t>(i)] = i;
  EXPECT_LT(nystrom_kernel_error(kernel, pts, piv, sample), 1e-6);
}

TEST(Centres, PivotedPoolAndDuplicates) {
  const int N = 2;
  Matrix X = random_inputs(500, N, 10);
  X.bottomRows(100) = X.topRows(100);
  const RbfKernel kernel(N, 1.0);
  const PointSet pts = kernel.prepare(X);
  const std::vector<Index> a = pivoted_cholesky_centres(kernel, pts, 50, 200, 3);
  const std::vector<Index> b = pivoted_cholesky_centres(kernel, pts, 120, 200, 3);
  EXPECT_TRUE(distinct_in_range(b, 500));
  EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin()));
  // No point is chosen together with its duplicate (its residual is zero).
  for (Index c : b) {
    if (c < 100) {
      EXPECT_EQ(std::count(b.begin(), b.end(), c + 400), 0);
    }
  }
  EXPECT_THROW(pivoted_cholesky_centres(kernel, pts, 250, 200, 3), std::invalid_argument);
}

TEST(Centres, LeverageScoresWithFullSketchAreExact) {
  const int N = 2;
  const Matrix X = random_inputs(333, N, 12);
  const double sigma = 1.5, lambda = 0.05;
  const RbfKernel kernel(N, sigma);
  const Matrix K = naive_gram(X, X, [&](const Vector& a, const Vector& b) { return naive_rbf(a, b, sigma); });
  const Matrix H = K * (K + lambda * Matrix::Identity(333, 333)).inverse();
  const Vector got = approximate_leverage_scores(kernel, kernel.prepare(X), lambda, 333, 1);
  EXPECT_LT((got / lambda - H.diagonal()).norm(), 1e-8 * H.diagonal().norm());
}

TEST(Centres, LeverageSamplingPrefersIsolatedPoints) {
  const int N = 1;
  Matrix X = random_inputs(420, N, 13, 0.05, 0.05);  // a tight cluster in (qd, qdd) ...
  for (Index i = 400; i < 420; ++i) {                // ... and 20 far-away points
    X(i, 1) = 30.0 * static_cast<double>(i - 399);
    X(i, 2) = -X(i, 1);
  }
  const RbfKernel kernel(N, 1.0);
  const PointSet pts = kernel.prepare(X);
  const std::vector<Index> c = leverage_score_centres(kernel, pts, 40, 1e-3, 2);
  EXPECT_TRUE(distinct_in_range(c, 420));
  const auto outliers = std::count_if(c.begin(), c.end(), [](Index i) { return i >= 400; });
  EXPECT_GE(outliers, 15);  // uniform sampling would pick about 2
  EXPECT_EQ(c, leverage_score_centres(kernel, pts, 40, 1e-3, 2));
  EXPECT_NE(c, leverage_score_centres(kernel, pts, 40, 1e-3, 3));
  EXPECT_THROW(leverage_score_centres(kernel, pts, 40, 0.0, 2), std::invalid_argument);
}

TEST(Centres, SelectionIsBitwiseEqualAtOneAndTwoThreads) {
  const Matrix X = random_inputs(3000, 3, 14);
  const RbfsKernel kernel(3, 2.0);
  const PointSet pts = kernel.prepare(X);
  CentreOptions o;
  o.leverage_lambda = 1e-3;
  for (CentreSelection m : {CentreSelection::Leverage, CentreSelection::Pivoted}) {
    o.method = m;
    set_num_threads(1);
    const auto one = select_centres(kernel, pts, 200, o);
    set_num_threads(2);
    const auto two = select_centres(kernel, pts, 200, o);
    set_num_threads(0);
    EXPECT_EQ(one, two) << to_string(m);
  }
  EXPECT_EQ(parse_centre_selection("pivoted"), CentreSelection::Pivoted);
  EXPECT_THROW(parse_centre_selection("random"), std::invalid_argument);
}

}  // namespace
}  // namespace dynkern
