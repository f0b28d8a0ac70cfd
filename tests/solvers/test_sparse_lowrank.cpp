// Sparse + low-rank KRR (Nyström + tapered residual, CHOLMOD + Woodbury)
// against dense formulas written here with the naive kernels of SPEC §2:
// the taper, the tapered residual (entries, pattern, positive
// semi-definiteness), the CHOLMOD solve by its residual, the fit against the
// dense K̃ solve, the limits r → ∞ (exact KRR) and r → 0 (Nyström with the
// residual's diagonal), cross-validation against dense per-fold refits, and
// bitwise determinism at 1 and 2 threads.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <numeric>

#include "core/symmetric_eigen.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/solvers/nystrom.hpp"
#include "dynkern/solvers/sparse_lowrank.hpp"
#include "support/random_data.hpp"
#include "solvers/sparse_cholesky.hpp"
#include "solvers/sparse_lowrank_detail.hpp"

namespace dynkern {
namespace {

using namespace testing;  // support/random_data.hpp: naive kernels, random inputs, smooth targets
using KernelFn = std::function<double(const Vector&, const Vector&)>;

double rel(const Matrix& a, const Matrix& b) { return (a - b).norm() / b.norm(); }

// Textbook Wendland functions φ_{d,k} for d = 3 (ℓ = 2 + k) and d = 21 (ℓ = 11 + k), ρ < 1.
double wendland_d3(int k, double r) {
  const double u = 1.0 - r;
  if (k == 0) return u * u;
  if (k == 1) return std::pow(u, 4) * (4.0 * r + 1.0);
  return std::pow(u, 6) * (35.0 * r * r + 18.0 * r + 3.0) / 3.0;
}
double wendland_d21(int k, double r) {
  const double u = 1.0 - r;
  if (k == 0) return std::pow(u, 11);
  if (k == 1) return std::pow(u, 13) * (13.0 * r + 1.0);
  return std::pow(u, 15) * (224.0 * r * r + 45.0 * r + 3.0) / 3.0;
}

// Rows `idx` of X.
Matrix rows_of(const Matrix& X, const std::vector<Index>& idx) {
  Matrix out(static_cast<Index>(idx.size()), X.cols());
  for (std::size_t c = 0; c < idx.size(); ++c) out.row(static_cast<Index>(c)) = X.row(idx[c]);
  return out;
}

// Dense pieces of K̃ = Q + (K − Q)∘T on the raw inputs X with centres C; the
// taper's distance is measured on the prepared features F (the input map).
struct Dense {
  Matrix K, Q, T, S;
};
Dense dense_pieces(const Matrix& X, const Matrix& C, const Matrix& F, const KernelFn& k, double radius, int smooth) {
  Dense d;
  d.K = naive_gram(X, X, k);
  const Matrix Knm = naive_gram(X, C, k);
  const Matrix Kmm = naive_gram(C, C, k);
  d.Q = Knm * Kmm.ldlt().solve(Knm.transpose());
  const Index n = X.rows();
  d.T.resize(n, n);
  for (Index i = 0; i < n; ++i) {
    for (Index j = 0; j < n; ++j) {
      const double rho = (F.row(i) - F.row(j)).norm() / radius;
      // Wendland φ_{d,k} by its closed form with ℓ = ⌊d/2⌋ + k + 1 (independent of the library's).
      const double l = static_cast<double>(F.cols() / 2 + smooth + 1);
      const double u = std::max(0.0, 1.0 - rho);
      double t = 0.0;
      if (smooth == 0) t = std::pow(u, l);
      if (smooth == 1) t = std::pow(u, l + 1) * ((l + 1) * rho + 1);
      if (smooth == 2) t = std::pow(u, l + 2) * ((l * l + 4 * l + 3) * rho * rho + (3 * l + 6) * rho + 3) / 3;
      d.T(i, j) = rho < 1.0 ? t : 0.0;
    }
  }
  d.S = (d.K - d.Q).cwiseProduct(d.T);
  return d;
}

Matrix to_dense(const detail::SparseSymmetric& s) {
  Matrix A = Matrix::Zero(s.n, s.n);
  for (Index j = 0; j < s.n; ++j) {
    for (auto p = s.col_ptr[static_cast<std::size_t>(j)]; p < s.col_ptr[static_cast<std::size_t>(j) + 1]; ++p) {
      const Index i = s.row[static_cast<std::size_t>(p)];
      EXPECT_LE(i, j);
      A(i, j) = s.value[static_cast<std::size_t>(p)];
      A(j, i) = s.value[static_cast<std::size_t>(p)];
    }
  }
  return A;
}

std::vector<Index> every(Index n, Index step) {
  std::vector<Index> v;
  for (Index i = 0; i < n; i += step) v.push_back(i);
  return v;
}

double max_distance(const PointSet& p) {
  double m = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    for (Index j = 0; j < i; ++j) m = std::max(m, (p.features.row(i) - p.features.row(j)).norm());
  }
  return m;
}
double min_distance(const PointSet& p) {
  double m = INFINITY;
  for (Index i = 0; i < p.size(); ++i) {
    for (Index j = 0; j < i; ++j) m = std::min(m, (p.features.row(i) - p.features.row(j)).norm());
  }
  return m;
}

Matrix predict(const Kernel& kernel, const PointSet& train, const SparseLowRankFit& fit, const PointSet& test) {
  PointSet c;
  c.features = train.features(fit.centres, Eigen::all);
  return predict_sparse_lowrank(kernel, fit.taper, c, fit.centre_weights, train, RadiusNeighbours(train), fit.alpha,
                                fit.residual_basis, test);
}

TEST(WendlandTaper, MatchesTheClosedFormsAndIsPositiveDefinite) {
  for (int k = 0; k <= 2; ++k) {
    const WendlandTaper t3{2.0, 3, k};
    for (double r : {0.0, 0.1, 0.37, 0.5, 0.99}) {
      EXPECT_NEAR(t3.of_squared_distance(4.0 * r * r), wendland_d3(k, r), 1e-14) << k << " " << r;
    }
    EXPECT_EQ(t3.of_squared_distance(4.0), 0.0);   // at the radius
    EXPECT_EQ(t3.of_squared_distance(25.0), 0.0);  // beyond
    EXPECT_EQ(t3.of_squared_distance(0.0), 1.0);
    const WendlandTaper t21{1.0, 21, k};
    EXPECT_EQ(t21.exponent(), 11 + k);
    for (double r : {0.05, 0.3, 0.8}) EXPECT_NEAR(t21.of_squared_distance(r * r), wendland_d21(k, r), 1e-14);
  }
  // Positive definite in R^d: the taper matrix of random points has no negative eigenvalue.
  for (int d : {3, 8, 21}) {
    const Matrix X = random_inputs(250, d, 90 + d);  // 3d coordinates; use the first d
    for (int k = 0; k <= 2; ++k) {
      const WendlandTaper t{0.6 * std::sqrt(static_cast<double>(d)), d, k};
      Matrix T(250, 250);
      for (Index i = 0; i < 250; ++i) {
        for (Index j = 0; j < 250; ++j) T(i, j) = t.of_squared_distance((X.row(i).head(d) - X.row(j).head(d)).squaredNorm());
      }
      const double lo = dynkern::detail::symmetric_eigen<Matrix>(T, false).values.minCoeff();
      EXPECT_GT(lo, -1e-10) << "d " << d << " k " << k;
    }
  }
  EXPECT_THROW((WendlandTaper{0.0, 3, 1}.validate()), std::invalid_argument);
  EXPECT_THROW((WendlandTaper{1.0, 0, 1}.validate()), std::invalid_argument);
  EXPECT_THROW((WendlandTaper{1.0, 3, 3}.validate()), std::invalid_argument);
}

struct Case {
  Kernel kernel;
  KernelFn k;
};
std::vector<Case> cases(int N) {
  return {{RbfKernel(N, 3.0), [](const Vector& a, const Vector& b) { return naive_rbf(a, b, 3.0); }},
          {RbfsKernel(N, 2.0), [N](const Vector& a, const Vector& b) { return naive_rbfs(a, b, N, 2.0); }},
          {PolKernel(N, 1.5), [N](const Vector& a, const Vector& b) { return naive_pol(a, b, N, 1.5); }}};
}

TEST(SparseLowRank, TaperedResidualMatchesDenseFormulaAndIsPositiveSemiDefinite) {
  const int N = 2;
  const Index n = 263;
  const Matrix X = random_inputs(n, N, 101);
  const std::vector<Index> centres = every(n, 11);  // 24 centres
  for (const Case& c : cases(N)) {
    const PointSet train = c.kernel.prepare(X);
    for (double radius : {0.8, 2.0}) {
      const SparseLowRankOptions opt;
      const detail::SparseSymmetric s = detail::tapered_residual(c.kernel, train, centres, radius, opt);
      const Dense d = dense_pieces(X, rows_of(X, centres), train.features, c.k, radius, 1);
      const Matrix S = to_dense(s);
      EXPECT_LT((S - d.S).norm(), 1e-9 * d.K.norm()) << c.kernel.describe() << " r " << radius;
      // The pattern: exactly the pairs within the radius (nonzero taper).
      Index within = 0;
      for (Index j = 0; j < n; ++j) {
        for (Index i = 0; i <= j; ++i) within += d.T(i, j) > 0.0 ? 1 : 0;
      }
      EXPECT_EQ(s.nnz(), within);
      EXPECT_LT(s.nnz(), n * (n + 1) / 2);  // sparse for these radii
      const double lo = dynkern::detail::symmetric_eigen<Matrix>(S, false).values.minCoeff();
      EXPECT_GT(lo, -1e-10 * d.K.norm()) << c.kernel.describe() << " r " << radius;
    }
  }
}

TEST(SparseCholeskyCholmod, SolvesByTheirResidualForEveryModeAndShift) {
  const int N = 3;
  const Index n = 611;
  const Matrix X = random_inputs(n, N, 111);
  const RbfsKernel kernel(N, 3.0);
  const PointSet train = kernel.prepare(X);
  const SparseLowRankOptions opt;
  const detail::SparseSymmetric s = detail::tapered_residual(kernel, train, every(n, 20), 2.5, opt);
  const Matrix A = to_dense(s);
  Matrix B(n, 37);  // not a multiple of the solve's 16-column blocks
  testing::Lcg g{7};
  for (Index i = 0; i < B.size(); ++i) B.data()[i] = g.uniform(-1, 1);
  for (SparseFactorization mode :
       {SparseFactorization::Auto, SparseFactorization::Simplicial, SparseFactorization::Supernodal}) {
    detail::SparseCholesky chol;
    ASSERT_EQ(chol.analyse(s, mode, nullptr, nullptr), Status::Successful);
    if (mode == SparseFactorization::Supernodal) {
      EXPECT_TRUE(chol.supernodal());
    }
    if (mode == SparseFactorization::Simplicial) {
      EXPECT_FALSE(chol.supernodal());
    }
    EXPECT_GE(chol.factor_nnz(), static_cast<double>(s.nnz()) - 1e-9);  // L has at least A's lower triangle
    for (double lambda : {1e-3, 1e-1, 10.0}) {  // one analysis, several numeric factorizations
      ASSERT_EQ(chol.factorize(s, lambda, nullptr), Status::Successful);
      Matrix Xs = B;
      chol.solve_in_place(Xs);
      const Matrix M = A + lambda * Matrix::Identity(n, n);
      EXPECT_LT((M * Xs - B).norm() / B.norm(), 1e-11) << to_string(mode) << " lambda " << lambda;
    }
    // A given ordering (the reverse), and a shift that makes it indefinite.
    std::vector<std::int64_t> perm(static_cast<std::size_t>(n));
    std::iota(perm.rbegin(), perm.rend(), std::int64_t{0});
    ASSERT_EQ(chol.analyse(s, mode, &perm, nullptr), Status::Successful);
    EXPECT_EQ(chol.ordering(), "given");
    ASSERT_EQ(chol.factorize(s, 0.5, nullptr), Status::Successful);
    Matrix Xs = B;
    chol.solve_in_place(Xs);
    EXPECT_LT(((A + 0.5 * Matrix::Identity(n, n)) * Xs - B).norm() / B.norm(), 1e-11);
    std::string why;
    EXPECT_EQ(chol.factorize(s, -1e3, &why), Status::NotPositiveDefinite);
    EXPECT_FALSE(why.empty());
  }
}

TEST(SparseLowRank, FitSolvesTheDenseSystemAndPredictsWithTheDenseFormula) {
  const int N = 2;
  const Index n = 301;
  const Matrix X = random_inputs(n, N, 121);
  const Matrix Y = smooth_targets(X, N);
  const Matrix Xt = random_inputs(45, N, 122);
  const std::vector<Index> centres = every(n, 9);
  const std::vector<double> lambda = {1e-2, 1e-1};
  for (const Case& c : cases(N)) {
    const PointSet train = c.kernel.prepare(X);
    SparseLowRankOptions opt;
    for (SparseFactorization mode : {SparseFactorization::Simplicial, SparseFactorization::Supernodal}) {
      opt.factorization = mode;
      const SparseLowRankFit fit = fit_sparse_lowrank_with_centres(c.kernel, train, Y, lambda, centres, 1.5, opt);
      ASSERT_EQ(fit.status, Status::Successful) << fit.message;
      ASSERT_EQ(fit.jitter, 0.0);
      EXPECT_EQ(fit.stats.factorizations, 2);
      EXPECT_EQ(fit.stats.samples, n);
      EXPECT_EQ(fit.stats.rank, static_cast<Index>(centres.size()));
      EXPECT_GT(fit.stats.nnz, n);
      EXPECT_GE(fit.stats.fill, 1.0);
      const Dense d = dense_pieces(X, rows_of(X, centres), train.features, c.k, 1.5, 1);
      const Matrix Kt = d.Q + d.S;
      for (Index j = 0; j < 2; ++j) {
        const Vector a = (Kt + lambda[static_cast<std::size_t>(j)] * Matrix::Identity(n, n)).ldlt().solve(Y.col(j));
        EXPECT_LT((fit.alpha.col(j) - a).norm() / a.norm(), 1e-7) << c.kernel.describe() << " output " << j;
      }
      // Predictions: k_m(x)ᵀ K_mm⁻¹ K_mn α + Σ_j T(x, x_j)(k(x, x_j) − k_m(x)ᵀ K_mm⁻¹ k_m(x_j)) α_j.
      const Matrix C = rows_of(X, centres);
      const PointSet test = c.kernel.prepare(Xt);
      const Matrix Ktm = naive_gram(Xt, C, c.k);
      const Matrix Ktn = naive_gram(Xt, X, c.k);
      const Matrix G = naive_gram(C, C, c.k).ldlt().solve(naive_gram(C, X, c.k));
      Matrix T(Xt.rows(), n);
      for (Index i = 0; i < Xt.rows(); ++i) {
        for (Index j = 0; j < n; ++j) {
          T(i, j) = WendlandTaper{1.5, static_cast<int>(train.features.cols()), 1}.of_squared_distance(
              (test.features.row(i) - train.features.row(j)).squaredNorm());
        }
      }
      const Matrix ref = (Ktm * G + (Ktn - Ktm * G).cwiseProduct(T)) * fit.alpha;
      EXPECT_LT(rel(predict(c.kernel, train, fit, test), ref), 1e-9) << c.kernel.describe();
    }
  }
}

TEST(SparseLowRank, LargeRadiusReproducesExactKrr) {
  const int N = 2;
  const Index n = 257;
  const Matrix X = random_inputs(n, N, 131);
  const Matrix Y = smooth_targets(X, N);
  const Matrix Xt = random_inputs(33, N, 132);
  const double lambda = 1e-2;
  for (const Case& c : cases(N)) {
    const PointSet train = c.kernel.prepare(X);
    const SparseLowRankOptions opt;
    const double radius = 1e8 * max_distance(train);  // T = 1 − O(1e-15) everywhere: K̃ = K
    const SparseLowRankFit fit = fit_sparse_lowrank_with_centres(c.kernel, train, Y, {lambda}, every(n, 17), radius, opt);
    ASSERT_EQ(fit.status, Status::Successful) << fit.message;
    EXPECT_EQ(fit.stats.nnz, n * (n + 1) / 2);
    const Matrix K = naive_gram(X, X, c.k);
    const Matrix ref = naive_gram(Xt, X, c.k) * (K + lambda * Matrix::Identity(n, n)).ldlt().solve(Y);
    EXPECT_LT(rel(predict(c.kernel, train, fit, c.kernel.prepare(Xt)), ref), 1e-6) << c.kernel.describe();
  }
}

TEST(SparseLowRank, TinyRadiusReproducesNystromWithTheResidualDiagonal) {
  const int N = 2;
  const Index n = 280;
  const Matrix X = random_inputs(n, N, 141);
  const Matrix Y = smooth_targets(X, N);
  const Matrix Xt = random_inputs(40, N, 142);
  const std::vector<Index> centres = every(n, 7);
  const Matrix C = rows_of(X, centres);
  const double lambda = 1e-1;
  for (const Case& c : cases(N)) {
    const PointSet train = c.kernel.prepare(X);
    const SparseLowRankOptions opt;
    const double radius = 0.5 * min_distance(train);  // no pair but the diagonal: S = diag(K − Q)
    const SparseLowRankFit fit = fit_sparse_lowrank_with_centres(c.kernel, train, Y, {lambda}, centres, radius, opt);
    ASSERT_EQ(fit.status, Status::Successful) << fit.message;
    EXPECT_EQ(fit.stats.nnz, n);
    EXPECT_DOUBLE_EQ(fit.stats.fill, 1.0);
    const Matrix Knm = naive_gram(X, C, c.k);
    const Matrix Kmm = naive_gram(C, C, c.k);
    const Matrix Q = Knm * Kmm.ldlt().solve(Knm.transpose());
    const Vector D = (naive_gram(X, X, c.k) - Q).diagonal().cwiseMax(0.0);
    // Nyström with the same centres and the per-sample ridge λ + D_ii (FITC):
    Matrix M = Q;
    M.diagonal() += D + Vector::Constant(n, lambda);
    const Matrix alpha = M.ldlt().solve(Y);
    const Matrix Ktm = naive_gram(Xt, C, c.k);
    const Matrix ref = Ktm * Kmm.ldlt().solve(Knm.transpose() * alpha);
    const Matrix pred = predict(c.kernel, train, fit, c.kernel.prepare(Xt));
    EXPECT_LT(rel(pred, ref), 1e-8) << c.kernel.describe();
    // ... which is dynkern's Nyström up to the diagonal: |f_s − f_n| ≤ ‖K_tm K_mm⁻¹ K_mn‖ ‖D‖/λ ‖α_n‖.
    const NystromFit ny = fit_nystrom_with_centres(c.kernel, train, Y, {lambda}, centres);
    ASSERT_EQ(ny.status, Status::Successful);
    const Matrix pred_n = Ktm * ny.alpha;
    const Matrix alpha_n = (Q + lambda * Matrix::Identity(n, n)).ldlt().solve(Y);
    const Matrix P = Ktm * Kmm.ldlt().solve(Knm.transpose());
    const double bound = P.operatorNorm() * D.maxCoeff() / lambda * alpha_n.norm();
    EXPECT_LE((pred - pred_n).norm(), 1.01 * bound + 1e-9 * pred_n.norm()) << c.kernel.describe();
  }
  // Where the residual vanishes (every sample a copy of a centre) it is Nyström exactly.
  Matrix Xd(2 * 40, 3 * N);
  Xd.topRows(40) = X.topRows(40);
  Xd.bottomRows(40) = X.topRows(40);
  const Matrix Yd = smooth_targets(Xd, N) + Matrix::Constant(80, N, 0.01);
  const RbfsKernel kernel(N, 2.0);
  const PointSet train = kernel.prepare(Xd);
  const SparseLowRankOptions opt;
  const SparseLowRankFit fit = fit_sparse_lowrank_with_centres(kernel, train, Yd, {lambda}, every(40, 1), 1e-6, opt);
  ASSERT_EQ(fit.status, Status::Successful) << fit.message;
  const NystromFit ny = fit_nystrom_with_centres(kernel, train, Yd, {lambda}, every(40, 1));
  const PointSet test = kernel.prepare(Xt);
  PointSet cs;
  cs.features = train.features.topRows(40);
  EXPECT_LT(rel(predict(kernel, train, fit, test), gram_cross(kernel, test, cs) * ny.alpha), 1e-8);
}

TEST(SparseLowRank, CrossValidationEqualsDenseRefitsPerFold) {
  const int N = 2;
  const Index n = 240;
  const Matrix X = random_inputs(n, N, 151);
  const Matrix Y = smooth_targets(X, N);
  const RbfsKernel kernel(N, 2.0);
  auto k = [](const Vector& a, const Vector& b) { return naive_rbfs(a, b, 2, 2.0); };
  const PointSet train = kernel.prepare(X);
  std::vector<int> folds(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) folds[static_cast<std::size_t>(i)] = static_cast<int>((i * 7) % 3);
  const std::vector<Index> centres = every(n, 8);
  const std::vector<double> lambdas = {1e-2, 1.0};
  const std::vector<double> radii = {1.2, 2.5};
  for (bool center : {false, true}) {
    const SparseLowRankCvErrors e =
        sparse_lowrank_cv_errors_with_centres(kernel, train, Y, folds, lambdas, radii, centres, {}, center);
    ASSERT_EQ(e.status, Status::Successful) << e.message;
    EXPECT_EQ(e.failures, 0) << e.message;
    EXPECT_EQ(e.factorizations, 2 * 3 * 2);
    for (std::size_t r = 0; r < radii.size(); ++r) {
      const Dense d = dense_pieces(X, rows_of(X, centres), train.features, k, radii[r], 1);
      const Matrix Kt = d.Q + d.S;
      Matrix mean = Matrix::Zero(2, N);
      for (int f = 0; f < 3; ++f) {
        std::vector<Index> R, V;
        for (Index i = 0; i < n; ++i) (folds[static_cast<std::size_t>(i)] == f ? V : R).push_back(i);
        for (std::size_t l = 0; l < lambdas.size(); ++l) {
          Matrix yr = Y(R, Eigen::all);
          Eigen::RowVectorXd offset = Eigen::RowVectorXd::Zero(N);
          if (center) offset = yr.colwise().mean();
          yr.rowwise() -= offset;
          const Matrix A = Matrix(Kt(R, R)) + lambdas[l] * Matrix::Identity(static_cast<Index>(R.size()), static_cast<Index>(R.size()));
          Matrix pred = Matrix(Kt(V, R)) * A.ldlt().solve(yr);
          pred.rowwise() += offset;
          const Eigen::RowVectorXd mse = (Matrix(Y(V, Eigen::all)) - pred).array().square().colwise().mean();
          for (Index j = 0; j < N; ++j) {
            EXPECT_NEAR(e.mse[r][static_cast<std::size_t>(f)](static_cast<Index>(l), j), mse[j], 1e-8 * mse[j]);
          }
          mean.row(static_cast<Index>(l)) += static_cast<double>(V.size()) / n * mse;
        }
      }
      EXPECT_LT((e.mean_mse[r] - mean).norm(), 1e-8 * mean.norm());
    }
  }
}

TEST(SparseLowRank, CrossValidationErrorsAreBitwiseEqualAtOneAndTwoThreads) {
  const int N = 3;
  const Index n = 1200;
  const Matrix X = random_inputs(n, N, 191);
  const Matrix Y = smooth_targets(X, N);
  const RbfsKernel kernel(N, 4.0);
  const PointSet train = kernel.prepare(X);
  std::vector<int> folds(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) folds[static_cast<std::size_t>(i)] = static_cast<int>((i * 5) % 4);
  SparseLowRankOptions opt;
  opt.rank = 50;
  std::vector<SparseLowRankCvErrors> runs;
  for (int threads : {1, 2}) {
    set_num_threads(threads);
    runs.push_back(sparse_lowrank_cv_errors(kernel, train, Y, folds, {1e-3, 1e-1}, {1.5, 2.5}, opt));
    ASSERT_EQ(runs.back().status, Status::Successful) << runs.back().message;
  }
  set_num_threads(0);
  EXPECT_EQ(runs[0].centres, runs[1].centres);
  EXPECT_EQ(runs[0].analyses, 2 * (1 + 4));
  for (std::size_t r = 0; r < 2; ++r) {
    EXPECT_TRUE(runs[0].mean_mse[r] == runs[1].mean_mse[r]) << r;
    EXPECT_GT(runs[0].stats[r].nnz, n);
  }
  EXPECT_LT(runs[0].stats[0].nnz, runs[0].stats[1].nnz);
}

TEST(SparseLowRank, BitwiseEqualAtOneAndTwoThreadsAndChoosesCentres) {
  const int N = 3;
  const Index n = 1500;
  const Matrix X = random_inputs(n, N, 161);
  const Matrix Y = smooth_targets(X, N);
  const RbfsKernel kernel(N, 4.0);
  const PointSet train = kernel.prepare(X);
  const PointSet test = kernel.prepare(random_inputs(300, N, 162));
  SparseLowRankOptions opt;
  opt.rank = 60;
  opt.centres.seed = 5;
  std::vector<SparseLowRankFit> fits;
  std::vector<Matrix> preds;
  for (int threads : {1, 2}) {
    set_num_threads(threads);
    fits.push_back(fit_sparse_lowrank(kernel, train, Y, {1e-2}, 2.0, opt));
    ASSERT_EQ(fits.back().status, Status::Successful) << fits.back().message;
    preds.push_back(predict(kernel, train, fits.back(), test));
  }
  set_num_threads(0);
  EXPECT_EQ(fits[0].centres, fits[1].centres);
  EXPECT_EQ(fits[0].rank(), 60);
  EXPECT_TRUE(fits[0].alpha == fits[1].alpha);
  EXPECT_TRUE(fits[0].centre_weights == fits[1].centre_weights);
  EXPECT_TRUE(fits[0].residual_basis == fits[1].residual_basis);
  EXPECT_TRUE(preds[0] == preds[1]);
  EXPECT_GT(fits[0].stats.neighbours, 1.0);
  EXPECT_GT(fits[0].stats.factor_bytes, 0.0);
}

TEST(SparseLowRank, DefaultRadiiGiveAboutTheRequestedNeighbourCounts) {
  const Index n = 2000;
  const RbfsKernel kernel(3, 2.0);
  const PointSet p = kernel.prepare(random_inputs(n, 3, 181));
  const std::vector<double> radii = taper_radii_for_neighbours(p, {16.0, 64.0, 256.0});
  ASSERT_EQ(radii.size(), 3u);
  EXPECT_LT(radii[0], radii[1]);
  EXPECT_LT(radii[1], radii[2]);
  for (std::size_t c = 0; c < 3; ++c) {
    // Mean count of points within the radius (itself included), by brute force over all pairs.
    double count = 0;
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j < n; ++j) count += (p.features.row(i) - p.features.row(j)).norm() < radii[c] ? 1 : 0;
    }
    count /= static_cast<double>(n);
    const double want = 16.0 * std::pow(4.0, static_cast<double>(c));
    EXPECT_GT(count, 0.7 * want) << want;  // a 256-point subsample estimate
    EXPECT_LT(count, 1.3 * want) << want;
  }
  EXPECT_THROW(taper_radii_for_neighbours(p, {0.5}), std::invalid_argument);
}

TEST(SparseLowRank, InvalidInputThrowsAndOversizedFactorIsAStatus) {
  const int N = 2;
  const Matrix X = random_inputs(100, N, 171);
  const Matrix Y = smooth_targets(X, N);
  const RbfsKernel kernel(N, 2.0);
  const PointSet train = kernel.prepare(X);
  SparseLowRankOptions opt;
  opt.rank = 10;
  EXPECT_THROW(fit_sparse_lowrank(kernel, train, Y, {1e-2}, 0.0, opt), std::invalid_argument);
  EXPECT_THROW(fit_sparse_lowrank(kernel, train, Y, {1e-2}, std::nan(""), opt), std::invalid_argument);
  SparseLowRankOptions bad = opt;
  bad.rank = 101;
  EXPECT_THROW(fit_sparse_lowrank(kernel, train, Y, {1e-2}, 1.0, bad), std::invalid_argument);
  bad = opt;
  bad.taper_smoothness = 3;
  EXPECT_THROW(fit_sparse_lowrank(kernel, train, Y, {1e-2}, 1.0, bad), std::invalid_argument);
  EXPECT_THROW(fit_sparse_lowrank(kernel, train, Y, {-1.0}, 1.0, opt), std::invalid_argument);
  Matrix Ynan = Y;
  Ynan(3, 1) = std::nan("");
  EXPECT_THROW(fit_sparse_lowrank(kernel, train, Ynan, {1e-2}, 1.0, opt), std::invalid_argument);
  EXPECT_THROW(fit_sparse_lowrank(kernel, train, Y.topRows(50), {1e-2}, 1.0, opt), std::invalid_argument);
  SparseLowRankOptions tiny = opt;
  tiny.max_factor_bytes = 1000.0;
  const SparseLowRankFit fit = fit_sparse_lowrank(kernel, train, Y, {1e-2}, 1e3, tiny);  // every pair
  EXPECT_NE(fit.status, Status::Successful);
  EXPECT_NE(fit.message.find("taper radius"), std::string::npos) << fit.message;
  // n = 1: one centre, S = [K − Q] = [0] (up to rounding), λ > 0.
  SparseLowRankOptions single;
  single.rank = 1;
  const SparseLowRankFit one = fit_sparse_lowrank(kernel, kernel.prepare(X.topRows(1)), Y.topRows(1), {0.5}, 1.0, single);
  ASSERT_EQ(one.status, Status::Successful) << one.message;
  const double k11 = naive_rbfs(X.row(0).transpose(), X.row(0).transpose(), N, 2.0);
  EXPECT_NEAR(one.alpha(0, 0), Y(0, 0) / (k11 + 0.5), 1e-12);
}

}  // namespace
}  // namespace dynkern
