#include "dynkern/core/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "dynkern/core/error.hpp"

namespace dynkern {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// sqrt(mean(v²)) without overflow or underflow in the squares: scaled by the
// largest |v| (the classic two-pass norm). +inf when some v is not finite.
double root_mean_square(const Eigen::ArrayXd& v, double peak) {
  if (!std::isfinite(peak)) return std::numeric_limits<double>::infinity();
  if (peak == 0.0) return 0.0;
  return peak * std::sqrt((v / peak).square().mean());
}

// Population standard deviation of a column, computed on the column scaled
// by its largest magnitude (targets near 1e308 neither overflow nor lose the
// mean). NaN for a constant column: its variance is exactly 0, which rounding
// in the mean would otherwise turn into a tiny positive number (40 identical
// rows gave nMSE 5.4e13).
double standard_deviation(const Eigen::ArrayXd& t) {
  if (t.maxCoeff() == t.minCoeff()) return kNaN;
  const double scale = t.abs().maxCoeff();
  const Eigen::ArrayXd s = t / scale;
  const Eigen::ArrayXd d = s - s.mean();
  return scale * root_mean_square(d, d.abs().maxCoeff());
}

}  // namespace

bool ErrorSummary::finite() const {
  auto ok = [](const Vector& v) { return v.allFinite(); };
  return ok(rms) && ok(peak) && ok(mse) && std::isfinite(rms_all) && std::isfinite(peak_all) &&
         (nmse.array().isFinite() || nmse.array().isNaN()).all() && (std::isfinite(nmse_mean) || std::isnan(nmse_mean));
}

ErrorSummary prediction_errors(const MatrixCRef& predicted, const MatrixCRef& target) {
  if (predicted.rows() != target.rows() || predicted.cols() != target.cols()) {
    throw_invalid("prediction shape", std::to_string(target.rows()) + " x " + std::to_string(target.cols()),
                  std::to_string(predicted.rows()) + " x " + std::to_string(predicted.cols()));
  }
  if (target.rows() == 0) throw_invalid("prediction rows", ">= 1", "0");
  const Matrix e = predicted - target;
  const Index N = target.cols();
  Vector rms(N), sd(N);
  const Vector peak = e.array().abs().colwise().maxCoeff().transpose();
  for (Index j = 0; j < N; ++j) {
    rms[j] = root_mean_square(e.col(j).array(), peak[j]);
    sd[j] = standard_deviation(target.col(j).array());
  }
  return error_summary(rms, peak, sd);
}

ErrorSummary error_summary(const Vector& rms, const Vector& peak, const Vector& sd) {
  const Index N = rms.size();
  ErrorSummary s;
  s.rms = rms;
  s.peak = peak;
  s.mse = rms.array().square();
  s.nmse.resize(N);
  double defined = 0.0, nmse_sum = 0.0;
  for (Index j = 0; j < N; ++j) {
    // (rms/sd)² rather than mse/var: finite whenever the ratio is, even when
    // mse or var alone would overflow.
    s.nmse[j] = std::isnan(sd[j]) ? kNaN : (s.rms[j] / sd[j]) * (s.rms[j] / sd[j]);
    if (!std::isnan(s.nmse[j])) {
      nmse_sum += s.nmse[j];
      defined += 1.0;
    }
  }
  s.nmse_mean = defined > 0.0 ? nmse_sum / defined : kNaN;
  s.peak_all = s.peak.maxCoeff();
  // Over all joints: the per-joint RMS combined on the scale of the largest.
  const double largest = s.rms.maxCoeff();
  s.rms_all = root_mean_square(s.rms.array(), largest);
  return s;
}

double to_db(double value) {
  return value > 0.0 ? 20.0 * std::log10(value) : -std::numeric_limits<double>::infinity();
}

}  // namespace dynkern
