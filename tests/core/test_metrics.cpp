// prediction_errors against naive loops (long double) and closed forms: RMS,
// peak error (PE) and normalised MSE per joint and over all joints, and dB.
#include <gtest/gtest.h>

#include <algorithm>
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
  long double all_se = 0, all_peak = 0;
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
    EXPECT_NEAR(s.rms[j], std::sqrt(se / n), 1e-12 * std::sqrt(se / n));
    mean_nmse += (se / n) / var / N;
    for (Index i = 0; i < n; ++i) {
      const long double e = static_cast<long double>(predicted(i, j)) - target(i, j);
      all_se += e * e;
      all_peak = std::max(all_peak, std::fabs(e));
    }
  }
  EXPECT_NEAR(s.nmse_mean, mean_nmse, 1e-12 * mean_nmse);
  // Over all joints: RMS over every (sample, joint) error, PE their largest |e|.
  const double rms_all = static_cast<double>(std::sqrt(all_se / (n * N)));
  EXPECT_NEAR(s.rms_all, rms_all, 1e-12 * rms_all);
  EXPECT_EQ(s.peak_all, static_cast<double>(all_peak));
  // Predicting the target mean gives nMSE 1 exactly (up to rounding).
  Matrix mean_pred = target;
  for (int j = 0; j < N; ++j) mean_pred.col(j).setConstant(target.col(j).mean());
  const ErrorSummary m = prediction_errors(mean_pred, target);
  for (int j = 0; j < N; ++j) EXPECT_NEAR(m.nmse[j], 1.0, 1e-12);
}

TEST(Metrics, ClosedFormsOnARampWithAlternatingErrors) {
  // Targets a ramp a_j + b_j·i (i = 0 … n−1), predictions off by ±c_j in
  // turn: MSE c², RMS = PE = |c|, variance b²(n² − 1)/12, so nMSE =
  // 12c²/(b²(n² − 1)); over all joints RMS = sqrt(mean c²), PE = max |c|.
  const Index n = 64;
  const double a[3] = {-3.0, 0.5, 100.0}, b[3] = {0.25, 2.0, -1.5}, c[3] = {0.5, -0.25, 2.0};
  Matrix target(n, 3), predicted(n, 3);
  for (Index i = 0; i < n; ++i) {
    for (int j = 0; j < 3; ++j) {
      target(i, j) = a[j] + b[j] * static_cast<double>(i);
      predicted(i, j) = target(i, j) + (i % 2 == 0 ? c[j] : -c[j]);
    }
  }
  const ErrorSummary s = prediction_errors(predicted, target);
  double mean_c2 = 0, nmse_mean = 0;
  for (int j = 0; j < 3; ++j) {
    const double c2 = c[j] * c[j];
    const double nmse = 12.0 * c2 / (b[j] * b[j] * static_cast<double>(n * n - 1));
    EXPECT_NEAR(s.mse[j], c2, 1e-13 * c2) << j;
    EXPECT_NEAR(s.rms[j], std::abs(c[j]), 1e-13 * std::abs(c[j])) << j;
    EXPECT_NEAR(s.peak[j], std::abs(c[j]), 1e-13 * std::abs(c[j])) << j;
    EXPECT_NEAR(s.nmse[j], nmse, 1e-12 * nmse) << j;
    mean_c2 += c2 / 3.0;
    nmse_mean += nmse / 3.0;
  }
  EXPECT_NEAR(s.rms_all, std::sqrt(mean_c2), 1e-13 * std::sqrt(mean_c2));
  EXPECT_NEAR(s.peak_all, 2.0, 1e-13);
  EXPECT_NEAR(s.nmse_mean, nmse_mean, 1e-12 * nmse_mean);
  // dB: 20·log10.
  EXPECT_NEAR(to_db(0.1), -20.0, 1e-12);
  EXPECT_NEAR(to_db(1000.0), 60.0, 1e-12);
  EXPECT_EQ(to_db(0.0), -std::numeric_limits<double>::infinity());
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
