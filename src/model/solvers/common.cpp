// What the solver strategies share (src/model/solvers/solvers.hpp).
#include <cmath>
#include <limits>
#include <string>

#include "model/solvers/solvers.hpp"

namespace dynkern::detail {

Matrix centred_targets(const MatrixCRef& Y, bool center, const distributed::Partition* rows) {
  Matrix targets = Y;
  if (!center) return targets;
  if (rows == nullptr) {
    targets.rowwise() -= Y.colwise().mean();
    return targets;
  }
  Vector mean = Y.colwise().sum().transpose();  // Σ over this rank's rows, then over the ranks
  rows->comm->sum(mean.data(), static_cast<std::size_t>(mean.size()));
  mean /= static_cast<double>(rows->total);
  targets.rowwise() -= mean.transpose();
  return targets;
}

Matrix ridge_residual(const Matrix& alpha, const std::vector<double>& lambda) {
  return alpha * Eigen::Map<const Vector>(lambda.data(), static_cast<Index>(lambda.size())).asDiagonal();
}

CvErrors lowrank_cv_errors(Status status, const std::string& message, Matrix mean_mse) {
  CvErrors e;
  e.status = status;
  e.message = message;
  if (status == Status::Successful) {
    for (Index i = 0; i < mean_mse.size(); ++i) {
      if (!std::isfinite(mean_mse.data()[i])) mean_mse.data()[i] = std::numeric_limits<double>::infinity();
    }
    e.mse.push_back(std::move(mean_mse));
  }
  return e;
}

}  // namespace dynkern::detail
