#include "dynkern/distributed/metrics.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "dynkern/core/error.hpp"

namespace dynkern::distributed {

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
  // Pass 1: Σe², Σt per joint; peaks.
  Vector sums(2 * N);
  Vector peaks(N);
  const Matrix e = predicted - target;
  sums.head(N) = e.array().square().colwise().sum().transpose();
  sums.tail(N) = target.colwise().sum().transpose();
  for (Index j = 0; j < N; ++j) peaks[j] = e.rows() > 0 ? e.col(j).cwiseAbs().maxCoeff() : 0.0;
  comm.sum(sums.data(), static_cast<std::size_t>(sums.size()));
  comm.max(peaks.data(), static_cast<std::size_t>(peaks.size()));
  // Pass 2: Σ(t − t̄)² per joint (the population variance, as on one process).
  const Vector mean = sums.tail(N) / n;
  Vector squares(N);
  for (Index j = 0; j < N; ++j) squares[j] = (target.col(j).array() - mean[j]).square().sum();
  comm.sum(squares.data(), static_cast<std::size_t>(squares.size()));
  return error_summary(sums.head(N) / n, squares / n, peaks);
}

}  // namespace dynkern::distributed
