#include "dynkern/distributed/metrics.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "dynkern/core/error.hpp"

namespace dynkern::distributed {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

ErrorSummary prediction_errors(const Communicator& comm, const MatrixCRef& predicted, const MatrixCRef& target) {
  if (comm.size() == 1) {
    ErrorSummary s;
    comm.run([&] { s = dynkern::prediction_errors(predicted, target); });
    return s;
  }
  const Index N = target.cols();
  const std::vector<std::int64_t> cols = comm.gather(static_cast<std::int64_t>(N));
  comm.run([&] {
    if (predicted.rows() != target.rows() || predicted.cols() != N) {
      throw_invalid("prediction shape", std::to_string(target.rows()) + " x " + std::to_string(N),
                    std::to_string(predicted.rows()) + " x " + std::to_string(predicted.cols()));
    }
    for (std::int64_t c : cols) {
      if (c != N) throw_invalid("prediction columns", std::to_string(N) + " on every rank", std::to_string(c));
    }
  });
  std::int64_t rows = target.rows();
  comm.sum(&rows, 1);
  comm.run([&] {
    if (rows == 0) throw_invalid("prediction rows", ">= 1", "0");
  });
  const auto n = static_cast<double>(rows);
  // The passes of the single-process measures (src/core/metrics.cpp: sums
  // of values scaled by their largest magnitude), each reduction over the
  // ranks: the peaks and extremes, the scaled sums, the peak deviations from
  // the mean, the scaled squared deviations.
  const Matrix e = predicted - target;
  const auto col_max = [](const auto& a) { return a.rows() > 0 ? a.maxCoeff() : -kInf; };
  Vector extremes(4 * N);  // |e| peak, max t, −min t, max |t|
  for (Index j = 0; j < N; ++j) {
    extremes[j] = col_max(e.col(j).array().abs());
    extremes[N + j] = col_max(target.col(j).array());
    extremes[2 * N + j] = col_max(-target.col(j).array());
    extremes[3 * N + j] = col_max(target.col(j).array().abs());
  }
  comm.max(extremes.data(), static_cast<std::size_t>(extremes.size()));
  const Vector peak = extremes.head(N);
  const auto scale_of = [](double m) { return m > 0.0 ? m : 1.0; };  // all-zero columns: any scale
  Vector sums(2 * N);  // Σ(e/peak)², Σ t/scale
  for (Index j = 0; j < N; ++j) {
    sums[j] = (e.col(j).array() / scale_of(peak[j])).square().sum();
    sums[N + j] = (target.col(j).array() / scale_of(extremes[3 * N + j])).sum();
  }
  comm.sum(sums.data(), static_cast<std::size_t>(sums.size()));
  Vector deviation_peak(N);  // max |t/scale − mean|
  for (Index j = 0; j < N; ++j) {
    const double mean = sums[N + j] / n;
    deviation_peak[j] = col_max((target.col(j).array() / scale_of(extremes[3 * N + j]) - mean).abs());
  }
  comm.max(deviation_peak.data(), static_cast<std::size_t>(deviation_peak.size()));
  Vector squares(N);  // Σ((t/scale − mean)/deviation peak)²
  for (Index j = 0; j < N; ++j) {
    const double mean = sums[N + j] / n;
    squares[j] = ((target.col(j).array() / scale_of(extremes[3 * N + j]) - mean) / scale_of(deviation_peak[j]))
                     .square()
                     .sum();
  }
  comm.sum(squares.data(), static_cast<std::size_t>(squares.size()));
  Vector rms(N), sd(N);
  for (Index j = 0; j < N; ++j) {
    rms[j] = !std::isfinite(peak[j]) ? kInf : peak[j] == 0.0 ? 0.0 : peak[j] * std::sqrt(sums[j] / n);
    const bool constant = extremes[N + j] == -extremes[2 * N + j];
    sd[j] = constant ? kNaN
                     : extremes[3 * N + j] * (deviation_peak[j] == 0.0 ? 0.0 : deviation_peak[j] * std::sqrt(squares[j] / n));
  }
  return error_summary(rms, peak, sd);
}

}  // namespace dynkern::distributed
