// The model layer over ranks — fit_model, the CV driver and fit_model_cv on
// each rank's rows — against the same calls on the whole data set (computed
// on every rank as the reference): the models predict alike (1e-10
// relative), the CV chooses the same candidates, the folds and grids are the
// whole set's.
#include <gtest/gtest.h>

#include <cmath>

#include "distributed/support.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/distributed/metrics.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/selection/cv.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

using distributed::LocalDataset;
using distributed::Partition;
using testing::relative;
using testing::rows_of;
using testing::world;

constexpr double kTolerance = 1e-10;

LocalDataset share_of(const Dataset& whole, const Partition& part) {
  LocalDataset local;
  local.rows = part;
  local.data.dof = whole.dof;
  local.data.X = rows_of(whole.X, part);
  local.data.tau = rows_of(whole.tau, part);
  return local;
}

FitOptions options_for(SolverKind solver) {
  FitOptions o;
  o.solver = solver;
  o.nystrom.rank = 60;
  o.nystrom.centres.method = CentreSelection::Pivoted;
  o.features.features = 80;
  o.scale_inputs = true;
  o.standardize_targets = true;
  return o;
}

TEST(DistributedModel, FitModelPredictsLikeTheSingleProcessModel) {
  const Dataset whole = testing::random_dataset(131, 2, 4);
  const Matrix test = testing::random_inputs(23, 2, 5);
  for (const SolverKind solver : {SolverKind::Nystrom, SolverKind::RandomFeatures, SolverKind::Exact}) {
    FitOptions o = options_for(solver);
    KernelParams kp;
    kp.type = KernelType::Rbfs;
    kp.sigma = 3.0;
    o.joints = {{kp, 1e-2}, {kp, 1e-3}};  // two λ: one part, two columns
    const FitResult single = fit_model(whole, o);
    ASSERT_EQ(single.status, Status::Successful) << single.message;
    for (const Partition& part : {distributed::even_partition(world(), whole.size()),
                                  testing::uneven_partition(whole.size())}) {
      const FitResult fit = fit_model(share_of(whole, part), o);
      ASSERT_EQ(fit.status, Status::Successful) << fit.message;
      EXPECT_EQ(fit.parts.size(), single.parts.size());
      EXPECT_LE(relative(fit.model.predict(test), single.model.predict(test)), kTolerance) << to_string(solver);
      EXPECT_LE(relative(fit.model.input.divisor, single.model.input.divisor), 1e-14);
      EXPECT_LE(relative(fit.model.target.scale, single.model.target.scale), 1e-14);
    }
  }
}

// The physics mean is identified on one process: over P > 1 ranks fit_model
// and fit_model_cv refuse it on every rank (an agreed InvalidArgument, no
// hang); with one rank the LocalDataset overloads give the one-process model.
TEST(DistributedModel, PhysicsMeanIsRefusedOverRanksAndFittedOnOne) {
  const RobotModel robot = random_robot(2, 7);
  const Dataset whole = simulate(robot, 60, 3, StateSampling{}, SimulationOptions{}).data;
  FitOptions o;
  o.mean = MeanOptions{robot, {}};
  CvOptions cv;
  cv.kernel = KernelType::Rbf;
  cv.folds = 3;
  const LocalDataset local = share_of(whole, distributed::even_partition(world(), whole.size()));
  if (world().size() > 1) {
    EXPECT_THROW(fit_model(local, o), InvalidArgument);
    EXPECT_THROW(fit_model_cv(local, cv, o), InvalidArgument);
    return;
  }
  const Matrix test = testing::random_inputs(9, 2, 5);
  const FitResult single = fit_model(whole, o);
  ASSERT_EQ(single.status, Status::Successful) << single.message;
  const FitResult fit = fit_model(local, o);
  ASSERT_EQ(fit.status, Status::Successful) << fit.message;
  EXPECT_EQ(fit.model.predict(test), single.model.predict(test));
  const FitResult single_cv = fit_model_cv(whole, cv, o);
  const FitResult fit_cv = fit_model_cv(local, cv, o);
  ASSERT_EQ(fit_cv.status, Status::Successful) << fit_cv.message;
  EXPECT_EQ(fit_cv.model.predict(test), single_cv.model.predict(test));
}

TEST(DistributedModel, SparseLowRankIsRefusedOnEveryRank) {
  if (world().size() < 2) GTEST_SKIP() << "one rank: the single-process path";
  const Dataset whole = testing::random_dataset(40, 2, 4);
  FitOptions o = options_for(SolverKind::SparseLowRank);
  o.sparse.rank = 10;
  KernelParams kp;
  kp.type = KernelType::Rbfs;
  o.joints = {{kp, 1e-2, 1.0}};
  EXPECT_THROW(fit_model(share_of(whole, distributed::even_partition(world(), whole.size())), o), InvalidArgument);
}

TEST(DistributedModel, CrossValidationChoosesTheSameCandidatesForRowsAndCandidatesModes) {
  const Dataset whole = testing::random_dataset(150, 2, 6);
  for (const SolverKind solver : {SolverKind::Nystrom, SolverKind::Exact}) {
    for (const CvSplit split : {CvSplit::Random, CvSplit::Contiguous}) {
      CvOptions cv;
      cv.kernel = KernelType::Rbfs;
      cv.folds = 3;
      cv.seed = 2;
      cv.split = split;
      // σ from the median heuristic (its sample gathered from the ranks); λ
      // where the systems are well conditioned: the scaled inputs differ from
      // one process's in the last bits (the column sums' order), which the
      // solves amplify by their condition number.
      cv.grid.lambda = {1e-2, 1e-1, 1.0};
      const FitOptions o = options_for(solver);
      CvResult single_cv;
      const FitResult single = fit_model_cv(whole, cv, o, &single_cv);
      ASSERT_EQ(single.status, Status::Successful);
      const Partition part = testing::uneven_partition(whole.size());
      CvResult cv_result;
      const FitResult fit = fit_model_cv(share_of(whole, part), cv, o, &cv_result);
      ASSERT_EQ(fit.status, Status::Successful);
      ASSERT_EQ(cv_result.grid.sigma.size(), single_cv.grid.sigma.size());
      for (std::size_t k = 0; k < single_cv.grid.sigma.size(); ++k) {
        EXPECT_NEAR(cv_result.grid.sigma[k], single_cv.grid.sigma[k], 1e-13 * single_cv.grid.sigma[k]);
      }
      EXPECT_EQ(cv_result.best, single_cv.best) << to_string(solver);
      ASSERT_EQ(cv_result.candidates.size(), single_cv.candidates.size());
      // The one-pass CV's errors come from yᵀy − 2wᵀZᵀy + wᵀZᵀZw, which
      // cancels where the fit is good and the weights large (wide kernels,
      // small λ): another grouping of the sums (other P) moves them by about
      // u·wᵀZᵀZw — measured up to 1e-9 of the error here (docs/distributed.md,
      // "Reproducibility"). The choice and the refit model must agree closely.
      for (std::size_t c = 0; c < cv_result.candidates.size(); ++c) {
        EXPECT_LE(relative(cv_result.candidates[c].mse, single_cv.candidates[c].mse), 1e-7);
      }
      // The folds: this rank's part of the whole set's (Rows), or all of them (Candidates).
      const std::vector<int>& all = single_cv.folds;
      const std::vector<int> mine(all.begin() + part.first, all.begin() + part.first + part.count);
      EXPECT_EQ(cv_result.folds, solver == SolverKind::Exact ? all : mine);
      EXPECT_EQ(cv_result.stats.failures, single_cv.stats.failures);
      const Matrix test = testing::random_inputs(11, 2, 7);
      EXPECT_LE(relative(fit.model.predict(test), single.model.predict(test)), kTolerance);
    }
  }
}

TEST(DistributedModel, SequenceTestAcrossRankBoundariesEqualsTheWholeSet) {
  // A trajectory (consecutive rows close) and shuffled rows.
  const Index n = 301;
  Matrix trajectory(n, 6);
  for (Index i = 0; i < n; ++i) {
    for (Index c = 0; c < 6; ++c) trajectory(i, c) = std::sin(0.01 * static_cast<double>(i) * (c + 1) + c);
  }
  const Matrix shuffled = testing::random_inputs(n, 2, 9);
  for (const Matrix* X : {static_cast<const Matrix*>(&trajectory), &shuffled}) {
    const SequenceTest single = detect_sequential_rows(*X);
    for (const Partition& part : {distributed::even_partition(world(), n), testing::uneven_partition(n)}) {
      const SequenceTest t = detect_sequential_rows(part, rows_of(*X, part));
      EXPECT_EQ(t.sequential, single.sequential);
      EXPECT_NEAR(t.consecutive, single.consecutive, 1e-12 * single.consecutive);
      EXPECT_NEAR(t.random, single.random, 1e-12 * single.random);
    }
  }
  EXPECT_TRUE(detect_sequential_rows(trajectory).sequential);
  EXPECT_FALSE(detect_sequential_rows(shuffled).sequential);
}

TEST(DistributedModel, GeneralInputsFitAndCvOverRanksEqualTheSingleProcess) {
  // General data (rbf on d = 5 inputs, k = 2 outputs): the layout comes from
  // the data on every rank, the scalings from all rows.
  testing::Lcg g{11};
  Dataset whole;
  whole.X.resize(97, 5);
  for (Index i = 0; i < whole.X.rows(); ++i) {
    for (Index c = 0; c < 5; ++c) whole.X(i, c) = g.uniform(-2.0, 2.0);
  }
  whole.tau.resize(whole.X.rows(), 2);
  whole.tau.col(0) = whole.X.col(0).array().sin() + whole.X.col(3).array() * whole.X.col(4).array();
  whole.tau.col(1) = (whole.X.col(1).array() - whole.X.col(2).array()).cos();
  Matrix test(13, 5);
  for (Index i = 0; i < test.rows(); ++i) {
    for (Index c = 0; c < 5; ++c) test(i, c) = g.uniform(-2.0, 2.0);
  }
  const Partition part = testing::uneven_partition(whole.size());
  KernelParams kp;
  kp.type = KernelType::Rbf;
  kp.sigma = 2.0;
  // (Raw inputs: InputScaling::fit takes 3N columns only, on one process too.)
  for (const SolverKind solver : {SolverKind::Nystrom, SolverKind::RandomFeatures, SolverKind::Exact}) {
    FitOptions o = options_for(solver);
    o.scale_inputs = false;
    o.joints = {{kp, 1e-2}};
    const FitResult single = fit_model(whole, o);
    ASSERT_EQ(single.status, Status::Successful) << single.message;
    const FitResult fit = fit_model(share_of(whole, part), o);
    ASSERT_EQ(fit.status, Status::Successful) << fit.message;
    EXPECT_EQ(fit.model.inputs, 5);
    EXPECT_LE(relative(fit.model.predict(test), single.model.predict(test)), kTolerance) << to_string(solver);
  }
  CvOptions cv;
  cv.kernel = KernelType::Rbf;
  cv.folds = 3;
  cv.grid.lambda = {1e-2, 1e-1};
  FitOptions o = options_for(SolverKind::Nystrom);
  o.scale_inputs = false;
  CvResult single_cv, cv_result;
  const FitResult single = fit_model_cv(whole, cv, o, &single_cv);
  const FitResult fit = fit_model_cv(share_of(whole, part), cv, o, &cv_result);
  ASSERT_EQ(single.status, Status::Successful);
  ASSERT_EQ(fit.status, Status::Successful);
  EXPECT_EQ(cv_result.best, single_cv.best);
  EXPECT_LE(relative(fit.model.predict(test), single.model.predict(test)), kTolerance);
}

TEST(DistributedModel, PredictionErrorsOverRanksEqualTheSingleProcessOnes) {
  // Joint 1 ordinary, joint 2 a constant target (nMSE undefined: NaN), joint
  // 3 near 1e300 (the scaled sums stay finite); an uneven split with a rank
  // that holds no rows.
  const Index n = 61;
  testing::Lcg g{5};
  Matrix target(n, 3), predicted(n, 3);
  for (Index i = 0; i < n; ++i) {
    target(i, 0) = g.uniform(-3.0, 3.0);
    target(i, 1) = 2.5;
    target(i, 2) = 1e300 * g.uniform(-1.0, 1.0);
    for (Index j = 0; j < 3; ++j) predicted(i, j) = target(i, j) + (j == 2 ? 1e299 : 0.1) * g.uniform(-1.0, 1.0);
  }
  const ErrorSummary single = prediction_errors(predicted, target);
  const Partition part = testing::uneven_partition(n);
  const ErrorSummary e = distributed::prediction_errors(world(), rows_of(predicted, part), rows_of(target, part));
  // (mse = rms² of joint 3 overflows, as on one process; the scaled RMS and nMSE do not.)
  ASSERT_TRUE(std::isfinite(e.rms[2]) && std::isfinite(e.nmse[2]) && std::isfinite(e.rms_all));
  EXPECT_TRUE(std::isnan(e.nmse[1]));
  EXPECT_TRUE(std::isnan(single.nmse[1]));
  for (Index j : {0, 2}) {
    EXPECT_NEAR(e.nmse[j], single.nmse[j], 1e-13 * single.nmse[j]);
    EXPECT_NEAR(e.rms[j], single.rms[j], 1e-13 * single.rms[j]);
    EXPECT_EQ(e.peak[j], single.peak[j]);
  }
  EXPECT_NEAR(e.rms_all, single.rms_all, 1e-13 * single.rms_all);
  EXPECT_NEAR(e.nmse_mean, single.nmse_mean, 1e-13 * single.nmse_mean);
  EXPECT_EQ(e.peak_all, single.peak_all);
  // An independent reference for joint 1: the textbook formulas in long double.
  long double se = 0, mean = 0, var = 0;
  for (Index i = 0; i < n; ++i) mean += target(i, 0);
  mean /= n;
  for (Index i = 0; i < n; ++i) {
    se += (predicted(i, 0) - target(i, 0)) * static_cast<long double>(predicted(i, 0) - target(i, 0));
    var += (target(i, 0) - mean) * (target(i, 0) - mean);
  }
  EXPECT_NEAR(e.nmse[0], static_cast<double>(se / var), 1e-13);
}

}  // namespace
}  // namespace dynkern
