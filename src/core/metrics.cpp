#include "dynkern/core/metrics.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "dynkern/core/error.hpp"

namespace dynkern {

ErrorSummary prediction_errors(const MatrixCRef& predicted, const MatrixCRef& target) {
  if (predicted.rows() != target.rows() || predicted.cols() != target.cols()) {
    throw_invalid("prediction shape", std::to_string(target.rows()) + " x " + std::to_string(target.cols()),
                  std::to_string(predicted.rows()) + " x " + std::to_string(predicted.cols()));
  }
  if (target.rows() == 0) throw_invalid("prediction rows", ">= 1", "0");
  const Matrix e = predicted - target;
  Vector variance(target.cols());
  for (Index j = 0; j < target.cols(); ++j) {
    const double mean = target.col(j).mean();
    variance[j] = (target.col(j).array() - mean).square().mean();
  }
  return error_summary(e.array().square().colwise().mean().transpose(), variance,
                       e.array().abs().colwise().maxCoeff().transpose());
}

ErrorSummary error_summary(const Vector& mse, const Vector& variance, const Vector& peak) {
  ErrorSummary s;
  s.mse = mse;
  s.rms = s.mse.array().sqrt();
  s.peak = peak;
  s.nmse.resize(s.mse.size());
  for (Index j = 0; j < s.mse.size(); ++j) {
    const double var = variance[j];
    const double m = s.mse[j];
    s.nmse[j] = var > 0.0 ? m / var : (m > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
  }
  s.nmse_mean = s.nmse.mean();
  s.rms_all = std::sqrt(s.mse.mean());
  s.peak_all = s.peak.maxCoeff();
  return s;
}

double to_db(double value) {
  return value > 0.0 ? 20.0 * std::log10(value) : -std::numeric_limits<double>::infinity();
}

}  // namespace dynkern
