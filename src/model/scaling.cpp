#include "dynkern/model/scaling.hpp"

#include <cmath>
#include <string>

#include "dynkern/core/error.hpp"

namespace dynkern {

namespace {
// Population standard deviation of each column; 1 where it is 0 (or not finite).
Vector column_std_or_one(const MatrixCRef& X) {
  Vector s(X.cols());
  for (Index c = 0; c < X.cols(); ++c) {
    const double mean = X.col(c).mean();
    const double var = (X.col(c).array() - mean).square().mean();
    const double sd = std::sqrt(var);
    s[c] = (sd > 0.0 && std::isfinite(sd)) ? sd : 1.0;
  }
  return s;
}

// The mean and the standard deviation (1 where 0 or not finite) of each
// column over every rank's rows: two collective sums.
void column_mean_std(const distributed::Partition& rows, const MatrixCRef& X, Vector& mean, Vector& sd) {
  const auto n = static_cast<double>(rows.total);
  mean = X.colwise().sum().transpose();
  rows.comm->sum(mean.data(), static_cast<std::size_t>(mean.size()));
  mean /= n;
  Vector squares(X.cols());
  for (Index c = 0; c < X.cols(); ++c) squares[c] = (X.col(c).array() - mean[c]).square().sum();
  rows.comm->sum(squares.data(), static_cast<std::size_t>(squares.size()));
  sd.resize(X.cols());
  for (Index c = 0; c < X.cols(); ++c) {
    const double s = std::sqrt(squares[c] / n);
    sd[c] = (s > 0.0 && std::isfinite(s)) ? s : 1.0;
  }
}
}  // namespace

Matrix InputScaling::apply(const MatrixCRef& X) const {
  if (empty()) return X;
  if (X.cols() != divisor.size()) {
    throw_invalid("input columns", std::to_string(divisor.size()), std::to_string(X.cols()));
  }
  return X.array().rowwise() / divisor.transpose().array();
}

InputScaling InputScaling::fit(const MatrixCRef& X, KernelType kernel) {
  // rbf scales every column, so it takes general data (SPEC §9) of any width.
  const bool rbf = kernel == KernelType::Rbf;
  if (X.rows() < 1 || X.cols() < 1 || (!rbf && X.cols() % 3 != 0)) {
    throw_invalid("inputs", rbf ? "n >= 1 rows of d >= 1 columns" : "n >= 1 rows of 3N columns",
                  std::to_string(X.rows()) + " x " + std::to_string(X.cols()));
  }
  const Index N = X.cols() / 3;
  InputScaling s;
  s.divisor = column_std_or_one(X);
  if (!rbf) s.divisor.head(N).setOnes();  // q stays in radians
  return s;
}

Matrix TargetScaling::standardise(const MatrixCRef& tau) const {
  if (empty()) return tau;
  if (tau.cols() != offset.size()) throw_invalid("target columns", std::to_string(offset.size()), std::to_string(tau.cols()));
  return (tau.rowwise() - offset.transpose()).array().rowwise() / scale.transpose().array();
}

void TargetScaling::restore(MatrixRef f) const {
  if (empty()) return;
  if (f.cols() != offset.size()) throw_invalid("target columns", std::to_string(offset.size()), std::to_string(f.cols()));
  f = (f.array().rowwise() * scale.transpose().array()).rowwise() + offset.transpose().array();
}

TargetScaling TargetScaling::fit(const MatrixCRef& tau) {
  if (tau.rows() < 1) throw_invalid("targets", ">= 1 row", "0");
  TargetScaling s;
  s.offset = tau.colwise().mean().transpose();
  s.scale = column_std_or_one(tau);
  return s;
}

TrainingData preprocess(const Dataset& train, bool scale_inputs, bool standardize_targets, KernelType kernel) {
  TrainingData data;
  data.dof = train.outputs();
  data.inputs = train.general() ? static_cast<int>(train.X.cols()) : 0;
  if (scale_inputs) data.input = InputScaling::fit(train.X, kernel);
  if (standardize_targets) data.target = TargetScaling::fit(train.tau);
  data.X = data.input.apply(train.X);
  data.Y = data.target.standardise(train.tau);
  return data;
}

TrainingData preprocess(const distributed::Partition& rows, const Dataset& local, bool scale_inputs,
                        bool standardize_targets, KernelType kernel) {
  TrainingData data;
  data.dof = local.outputs();
  data.inputs = local.general() ? static_cast<int>(local.X.cols()) : 0;
  data.rows = rows;
  rows.comm->run([&] {
    const Index width = local.general() ? local.X.cols() : 3 * static_cast<Index>(local.dof);
    if (rows.total < 1 || local.X.cols() != width || local.X.rows() != rows.count || local.tau.rows() != rows.count) {
      throw_invalid("inputs", "n >= 1 rows of " + std::to_string(width) + " columns (this rank: " +
                                  std::to_string(rows.count) + " rows)",
                    std::to_string(local.X.rows()) + " x " + std::to_string(local.X.cols()));
    }
  });
  Vector mean, sd;
  if (scale_inputs) {
    column_mean_std(rows, local.X, mean, sd);
    data.input.divisor = sd;
    if (kernel != KernelType::Rbf && !local.general()) data.input.divisor.head(local.dof).setOnes();  // q in radians
  }
  if (standardize_targets) {
    column_mean_std(rows, local.tau, mean, sd);
    data.target.offset = mean;
    data.target.scale = sd;
  }
  data.X = data.input.apply(local.X);
  data.Y = data.target.standardise(local.tau);
  return data;
}

}  // namespace dynkern
