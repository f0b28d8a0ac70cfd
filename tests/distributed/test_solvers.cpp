// The distributed solvers against the single-process solvers on the whole
// data set (computed on every rank as the reference): Nyström with each
// centre rule and formulation, random features, their CV errors, and exact
// KRR on ScaLAPACK. Tolerances: bit for bit with one rank (and between runs
// at the same P and any thread count), 1e-10 relative at any P.
#include <gtest/gtest.h>

#include <limits>
#include <numeric>

#include "distributed/support.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/solvers/exact.hpp"
#include "dynkern/solvers/nystrom.hpp"
#include "dynkern/solvers/random_features.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

using distributed::Partition;
using testing::relative;
using testing::rows_of;
using testing::same_bits;
using testing::world;

constexpr double kTolerance = 1e-10;

// A training set of n samples and the partitions the tests use: the even
// split and an uneven one (rank 0 without rows when P > 1).
struct Problem {
  static constexpr int kDof = 2;
  Index n = 157;  // not a multiple of any block size
  Matrix X = testing::random_inputs(n, kDof, 41);
  Matrix Y = testing::smooth_targets(X, kDof);
  std::vector<int> folds = fold_ids(n);

  static std::vector<int> fold_ids(Index n) {
    std::vector<int> f(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) f[static_cast<std::size_t>(i)] = static_cast<int>((i * 7) % 3);
    return f;
  }
  std::vector<int> local_folds(const Partition& p) const {
    return {folds.begin() + p.first, folds.begin() + p.first + p.count};
  }
};

std::vector<Partition> partitions(Index n) {
  return {distributed::even_partition(world(), n), testing::uneven_partition(n)};
}

// With one rank the distributed result must be the same bits; otherwise
// within kTolerance.
void expect_matches(const Matrix& distributed, const Matrix& single, const std::string& what) {
  if (world().size() == 1) {
    EXPECT_TRUE(same_bits(distributed, single)) << what;
  } else {
    EXPECT_LE(relative(distributed, single), kTolerance) << what;
  }
}

TEST(DistributedNystrom, EveryCentreRuleAndFormulationMatchesOneProcess) {
  const Problem pb;
  const Kernel kernel = RbfsKernel(Problem::kDof, 3.0);
  const PointSet all = kernel.prepare(pb.X);
  struct Case {
    CentreSelection rule;
    Index pool;
    NystromFormulation formulation;
  };
  for (const Case c : {Case{CentreSelection::Uniform, 0, NystromFormulation::Whitened},
                       Case{CentreSelection::Uniform, 0, NystromFormulation::Normal},
                       Case{CentreSelection::Leverage, 0, NystromFormulation::Auto},
                       Case{CentreSelection::Pivoted, 0, NystromFormulation::Whitened},      // the whole set as pool
                       Case{CentreSelection::Pivoted, 100, NystromFormulation::Whitened}}) {  // a sampled pool
    NystromOptions opt;
    opt.rank = 90;  // > one pivot panel of 64
    opt.centres.method = c.rule;
    opt.centres.pivot_pool = c.pool;
    opt.centres.seed = 5;
    opt.formulation = c.formulation;
    opt.block_rows = 37;
    const NystromFit single = fit_nystrom(kernel, all, pb.Y, {1e-3, 1e-2}, opt);
    ASSERT_EQ(single.status, Status::Successful);
    const std::string what = std::string(to_string(c.rule)) + " pool " + std::to_string(c.pool) + " " +
                             to_string(c.formulation);
    for (const Partition& part : partitions(pb.n)) {
      const NystromFit fit = fit_nystrom(part, kernel, kernel.prepare(rows_of(pb.X, part)), rows_of(pb.Y, part),
                                         {1e-3, 1e-2}, opt);
      ASSERT_EQ(fit.status, Status::Successful) << what;
      EXPECT_EQ(fit.centres, single.centres) << what;
      EXPECT_EQ(fit.jitter, single.jitter) << what;
      EXPECT_EQ(fit.formulation, single.formulation) << what;
      expect_matches(fit.alpha, single.alpha, what);
    }
  }
}

TEST(DistributedNystrom, SameBitsAtTheSamePAndAnyThreadCount) {
  const Problem pb;
  const Kernel kernel = PolKernel(Problem::kDof, 1.5);
  const Partition part = testing::uneven_partition(pb.n);
  const PointSet local = kernel.prepare(rows_of(pb.X, part));
  NystromOptions opt;
  opt.rank = 40;
  opt.centres.method = CentreSelection::Pivoted;
  opt.block_rows = 16;
  set_num_threads(1);
  const NystromFit one = fit_nystrom(part, kernel, local, rows_of(pb.Y, part), {1e-2}, opt);
  set_num_threads(2);
  const NystromFit two = fit_nystrom(part, kernel, local, rows_of(pb.Y, part), {1e-2}, opt);
  set_num_threads(0);
  ASSERT_EQ(one.status, Status::Successful);
  EXPECT_EQ(one.centres, two.centres);
  EXPECT_TRUE(same_bits(one.alpha, two.alpha));
}

TEST(DistributedNystrom, CrossValidationErrorsMatchOneProcess) {
  const Problem pb;
  const Kernel kernel = RbfKernel(Problem::kDof, 4.0);
  NystromOptions opt;
  opt.rank = 50;
  opt.centres.method = CentreSelection::Leverage;
  opt.block_rows = 29;
  const std::vector<double> grid = {1e-4, 1e-3, 1e-2, 1e-1, 1.0};  // 15 (fold, λ) systems shared out
  const NystromCvErrors single = nystrom_cv_errors(kernel, kernel.prepare(pb.X), pb.Y, pb.folds, grid, opt);
  ASSERT_EQ(single.status, Status::Successful);
  for (const Partition& part : partitions(pb.n)) {
    const NystromCvErrors cv = nystrom_cv_errors(part, kernel, kernel.prepare(rows_of(pb.X, part)),
                                                 rows_of(pb.Y, part), pb.local_folds(part), grid, opt);
    ASSERT_EQ(cv.status, Status::Successful);
    EXPECT_EQ(cv.centres, single.centres);
    expect_matches(cv.mean_mse, single.mean_mse, "mean_mse");
    for (std::size_t f = 0; f < single.mse.size(); ++f) expect_matches(cv.mse[f], single.mse[f], "mse");
  }
}

TEST(DistributedNystrom, ScalapackSolveOfLargeRankMatchesTheReplicatedSolve) {
  const Problem pb;
  const Kernel kernel = RbfsKernel(Problem::kDof, 2.0);
  NystromOptions opt;
  opt.rank = 150;  // two 128-row blocks on the grid
  opt.formulation = NystromFormulation::Whitened;
  const NystromFit single = fit_nystrom(kernel, kernel.prepare(pb.X), pb.Y, {1e-2, 3e-2}, opt);
  opt.scalapack_min_rank = 100;
  const Partition part = distributed::even_partition(world(), pb.n);
  const NystromFit fit =
      fit_nystrom(part, kernel, kernel.prepare(rows_of(pb.X, part)), rows_of(pb.Y, part), {1e-2, 3e-2}, opt);
  ASSERT_EQ(fit.status, Status::Successful);
  EXPECT_LE(relative(fit.alpha, single.alpha), kTolerance);
}

TEST(DistributedNystrom, InvalidTargetsOnOneRankFailOnEveryRank) {
  const Problem pb;
  const Kernel kernel = RbfKernel(Problem::kDof, 4.0);
  const Partition part = distributed::even_partition(world(), pb.n);
  Matrix y = rows_of(pb.Y, part);
  if (world().rank() == world().size() - 1) y(y.rows() - 1, 0) = std::numeric_limits<double>::quiet_NaN();
  NystromOptions opt;
  opt.rank = 10;
  try {
    fit_nystrom(part, kernel, kernel.prepare(rows_of(pb.X, part)), y, {1e-2}, opt);
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "targets: expected finite values, got NaN or Inf");
  }
  opt.rank = pb.n + 1;  // the same error everywhere
  EXPECT_THROW(fit_nystrom(part, kernel, kernel.prepare(rows_of(pb.X, part)), rows_of(pb.Y, part), {1e-2}, opt),
               InvalidArgument);
}

TEST(DistributedKernel, MklTraceScaleOverRanksEqualsTheWholeSet) {
  const Problem pb;
  const Kernel mkl = MklKernel(Problem::kDof, 1.0, 3.0, 0.4);
  const Kernel single = mkl.fitted_to(mkl.prepare(pb.X));
  for (const Partition& part : partitions(pb.n)) {
    const Kernel fitted = mkl.fitted_to(part, mkl.prepare(rows_of(pb.X, part)));
    const double got = fitted.params().trace_scale;
    const double want = single.params().trace_scale;
    if (world().size() == 1) {
      EXPECT_EQ(got, want);
    } else {
      EXPECT_NEAR(got, want, 1e-14 * want);
    }
  }
  const Kernel rbf = RbfKernel(Problem::kDof, 2.0);  // other kernels: unchanged
  const Partition part = distributed::even_partition(world(), pb.n);
  EXPECT_EQ(rbf.fitted_to(part, rbf.prepare(rows_of(pb.X, part))).params().sigma, 2.0);
}

TEST(DistributedRandomFeatures, FitsAndCrossValidationMatchOneProcess) {
  const Problem pb;
  struct Case {
    Kernel kernel;
    PolFeatures pol;
  };
  for (const Case& c : {Case{RbfsKernel(Problem::kDof, 2.0), PolFeatures::Auto},
                        Case{PolKernel(Problem::kDof, 1.0), PolFeatures::Random},  // the split uses all rows
                        Case{MklKernel(Problem::kDof, 1.0, 3.0, 0.4), PolFeatures::Auto}}) {
    RandomFeatureOptions opt;
    opt.features = 120;
    opt.seed = 3;
    opt.pol = c.pol;
    opt.block_rows = 33;
    const RandomFeatureFit single = fit_random_features(c.kernel, pb.X, pb.Y, {1e-2}, opt);
    const RandomFeatureCvErrors single_cv =
        random_feature_cv_errors(c.kernel, pb.X, pb.Y, pb.folds, {1e-3, 1e-1}, opt);
    ASSERT_EQ(single.status, Status::Successful);
    for (const Partition& part : partitions(pb.n)) {
      const RandomFeatureFit fit =
          fit_random_features(part, c.kernel, rows_of(pb.X, part), rows_of(pb.Y, part), {1e-2}, opt);
      ASSERT_EQ(fit.status, Status::Successful);
      EXPECT_EQ(fit.map.dimension(), single.map.dimension());
      EXPECT_TRUE(same_bits(fit.map.pol_product_frequencies, single.map.pol_product_frequencies));
      expect_matches(fit.weights, single.weights, c.kernel.describe());
      const RandomFeatureCvErrors cv = random_feature_cv_errors(part, c.kernel, rows_of(pb.X, part),
                                                                rows_of(pb.Y, part), pb.local_folds(part),
                                                                {1e-3, 1e-1}, opt);
      expect_matches(cv.mean_mse, single_cv.mean_mse, c.kernel.describe() + " cv");
    }
  }
}

TEST(DistributedExact, ScalapackMatchesTheTiledCholeskyForEveryLambdaAndSplit) {
  const Index n = 300;  // three 128-blocks, the last partial
  const Matrix X = testing::random_inputs(n, 2, 17);
  const Matrix Y = testing::smooth_targets(X, 2);
  const Kernel kernel = RbfsKernel(2, 2.0);
  const std::vector<double> lambda = {1e-2, 1e-1};  // two factorizations
  const ExactFit single = fit_exact(kernel, kernel.prepare(X), Y, lambda);
  ASSERT_EQ(single.status, Status::Successful);
  for (const Partition& part : partitions(n)) {
    const ExactFit fit = fit_exact(part, kernel, kernel.prepare(rows_of(X, part)), rows_of(Y, part), lambda);
    ASSERT_EQ(fit.status, Status::Successful) << fit.message;
    EXPECT_LE(relative(fit.alpha, single.alpha), kTolerance);
  }
}

TEST(DistributedExact, ASingularSystemFailsOnEveryRankLikeOneProcess) {
  Matrix X = testing::random_inputs(40, 2, 3);
  X.row(31) = X.row(2);  // a duplicate: K is singular, λ = 0 fails
  const Matrix Y = testing::smooth_targets(X, 2);
  const Kernel kernel = RbfKernel(2, 2.0);
  const ExactFit single = fit_exact(kernel, kernel.prepare(X), Y, {0.0});
  const Partition part = distributed::even_partition(world(), X.rows());
  const ExactFit fit = fit_exact(part, kernel, kernel.prepare(rows_of(X, part)), rows_of(Y, part), {0.0});
  EXPECT_EQ(single.status, Status::NotPositiveDefinite);
  EXPECT_EQ(fit.status, Status::NotPositiveDefinite);
  EXPECT_EQ(fit.alpha.size(), 0);
}

}  // namespace
}  // namespace dynkern
