// prediction_errors against naive loops, including the normalised MSE.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dynkern/core/error.hpp"
#include "dynkern/core/metrics.hpp"
#include "dynkern/core/random.hpp"

namespace dynkern {
namespace {

TEST(Metrics, NormalisedMseMatchesNaiveLoop) {
  Rng rng(3);
  const Index n = 37;  // not a multiple of anything
  const int N = 3;
  Matrix target(n, N), predicted(n, N);
  for (Index i = 0; i < n; ++i) {
    for (int j = 0; j < N; ++j) {
      target(i, j) = (j + 1) * 10.0 * rng.uniform() + 5.0 * j;  // very different scales and offsets
      predicted(i, j) = target(i, j) + (j + 1) * (rng.uniform() - 0.5);
    }
  }
  const ErrorSummary s = prediction_errors(predicted, target);
  double mean_nmse = 0;
  for (int j = 0; j < N; ++j) {
    double se = 0, sum = 0, peak = 0;
    for (Index i = 0; i < n; ++i) {
      se += (predicted(i, j) - target(i, j)) * (predicted(i, j) - target(i, j));
      sum += target(i, j);
      peak = std::max(peak, std::abs(predicted(i, j) - target(i, j)));
    }
    const double mean = sum / n;
    double var = 0;
    for (Index i = 0; i < n; ++i) var += (target(i, j) - mean) * (target(i, j) - mean);
    var /= n;
    EXPECT_NEAR(s.mse[j], se / n, 1e-12 * se / n);
    EXPECT_NEAR(s.nmse[j], (se / n) / var, 1e-12 * (se / n) / var);
    EXPECT_EQ(s.peak[j], peak);
    mean_nmse += (se / n) / var / N;
  }
  EXPECT_NEAR(s.nmse_mean, mean_nmse, 1e-12 * mean_nmse);
  // Predicting the target mean gives nMSE 1 exactly (up to rounding).
  Matrix mean_pred = target;
  for (int j = 0; j < N; ++j) mean_pred.col(j).setConstant(target.col(j).mean());
  const ErrorSummary m = prediction_errors(mean_pred, target);
  for (int j = 0; j < N; ++j) EXPECT_NEAR(m.nmse[j], 1.0, 1e-12);
}

TEST(Metrics, ConstantTargetAndSingleRow) {
  Matrix target(4, 2), predicted(4, 2);
  target << 1, 2, 1, 3, 1, 4, 1, 5;  // column 0 constant
  predicted = target;
  ErrorSummary s = prediction_errors(predicted, target);
  EXPECT_EQ(s.nmse[0], 0.0);
  EXPECT_EQ(s.nmse[1], 0.0);
  predicted(0, 0) += 1;
  s = prediction_errors(predicted, target);
  EXPECT_EQ(s.nmse[0], std::numeric_limits<double>::infinity());
  EXPECT_FALSE(std::isnan(s.nmse_mean));
  // n = 1: variance 0, exact prediction -> 0, not NaN.
  const ErrorSummary one = prediction_errors(target.topRows(1), target.topRows(1));
  EXPECT_EQ(one.nmse[0], 0.0);
  EXPECT_THROW(prediction_errors(target.topRows(2), target), InvalidArgument);
  EXPECT_THROW(prediction_errors(target.topRows(0), target.topRows(0)), InvalidArgument);
}

}  // namespace
}  // namespace dynkern
