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

TEST(Metrics, ConstantTargetHasNoNmse) {
  Matrix target(4, 2), predicted(4, 2);
  target << 1, 2, 1, 3, 1, 4, 1, 5;  // column 0 constant
  predicted = target;
  predicted(0, 1) += 1.0;
  ErrorSummary s = prediction_errors(predicted, target);
  EXPECT_TRUE(std::isnan(s.nmse[0]));  // no variance to normalise by
  EXPECT_DOUBLE_EQ(s.nmse[1], (1.0 / 4.0) / 1.25);  // var(2, 3, 4, 5) = 1.25
  EXPECT_EQ(s.nmse_mean, s.nmse[1]);  // the mean over the joints where nMSE exists
  EXPECT_TRUE(s.finite());
  predicted(0, 0) += 1;
  s = prediction_errors(predicted, target);
  EXPECT_TRUE(std::isnan(s.nmse[0]));
  EXPECT_EQ(s.rms[0], 0.5);  // sqrt(1/4)
  // 40 identical rows: the variance is exactly 0, not the rounding error of a
  // mean of 40 copies (which gave nMSE 5.4e13).
  Matrix same = Matrix::Constant(40, 1, 0.1);
  const ErrorSummary c = prediction_errors(Matrix(same.array() + 1e-3), same);
  EXPECT_TRUE(std::isnan(c.nmse[0]));
  EXPECT_TRUE(std::isnan(c.nmse_mean));  // no joint has one
  // n = 1: variance 0.
  const ErrorSummary one = prediction_errors(target.topRows(1), target.topRows(1));
  EXPECT_TRUE(std::isnan(one.nmse[0]));
  EXPECT_EQ(one.rms[0], 0.0);
  EXPECT_THROW(prediction_errors(target.topRows(2), target), InvalidArgument);
  EXPECT_THROW(prediction_errors(target.topRows(0), target.topRows(0)), InvalidArgument);
}

// RMS and peak scale with the data and nMSE does not: at 1e300 (and 1e-300)
// the measures must be those of the unscaled data times the scale, where the
// naive sums of squares would overflow (underflow).
TEST(Metrics, HugeAndTinyMagnitudesMatchScaledReference) {
  Rng rng(5);
  const Index n = 33;
  Matrix target(n, 2), predicted(n, 2);
  for (Index i = 0; i < n; ++i) {
    for (int j = 0; j < 2; ++j) {
      target(i, j) = rng.uniform() - 0.3 * j;
      predicted(i, j) = target(i, j) + 0.1 * (rng.uniform() - 0.5);
    }
  }
  const ErrorSummary ref = prediction_errors(predicted, target);
  for (double scale : {1e300, 1e-300}) {
    SCOPED_TRACE(scale);
    const ErrorSummary s = prediction_errors(predicted * scale, target * scale);
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(s.rms[j] / scale, ref.rms[j], 1e-13 * ref.rms[j]);
      EXPECT_NEAR(s.peak[j] / scale, ref.peak[j], 1e-13 * ref.peak[j]);
      EXPECT_NEAR(s.nmse[j], ref.nmse[j], 1e-12 * ref.nmse[j]);
    }
    EXPECT_NEAR(s.rms_all / scale, ref.rms_all, 1e-13 * ref.rms_all);
    EXPECT_NEAR(s.nmse_mean, ref.nmse_mean, 1e-12 * ref.nmse_mean);
    EXPECT_EQ(std::isinf(s.mse[0]), scale > 1.0);  // (1e299)² does not fit a double
  }
  // An error that overflows itself (inf - finite) is +inf, never NaN.
  Matrix p = predicted;
  p(3, 1) = std::numeric_limits<double>::infinity();
  const ErrorSummary bad = prediction_errors(p, target);
  EXPECT_FALSE(bad.finite());
  EXPECT_TRUE(std::isinf(bad.rms[1]));
  EXPECT_EQ(bad.rms[0], ref.rms[0]);
}

}  // namespace
}  // namespace dynkern
