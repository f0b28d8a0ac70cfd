#include "dynkern/identification/normal_equations.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "dynkern/core/error.hpp"

namespace dynkern {

namespace {

std::string dims(Index r, Index c) { return std::to_string(r) + " x " + std::to_string(c); }

}  // namespace

LeastSquaresProblem LeastSquaresProblem::restricted(const std::vector<Index>& columns) const {
  const Index p = parameters();
  for (Index c : columns) {
    if (c < 0 || c >= p) throw_invalid("columns", "indices in 0 .. " + std::to_string(p - 1), std::to_string(c));
  }
  LeastSquaresProblem r;
  r.gram = gram(columns, columns);
  r.rhs = rhs(columns);
  r.target_squares = target_squares;
  r.rows = rows;
  return r;
}

double LeastSquaresProblem::residual_sum_of_squares(const VectorCRef& x) const {
  const double value = x.dot(gram.selfadjointView<Eigen::Lower>() * x) - 2.0 * x.dot(rhs) + target_squares;
  return value > 0.0 ? value : 0.0;
}

void LeastSquaresProblem::validate() const {
  const Index p = rhs.size();
  if (gram.rows() != p || gram.cols() != p) throw_invalid("gram", dims(p, p), dims(gram.rows(), gram.cols()));
  if (!gram.allFinite() || !rhs.allFinite() || !std::isfinite(target_squares)) {
    throw_invalid("least-squares problem", "finite normal equations", "non-finite entries");
  }
  if (rows < 0) throw_invalid("rows", ">= 0", std::to_string(rows));
}

NormalEquations::NormalEquations(int dof, Index parameters) : dof_(dof) {
  if (dof < 1) throw_invalid("dof", ">= 1", std::to_string(dof));
  if (parameters < 1) throw_invalid("parameters", ">= 1", std::to_string(parameters));
  gram_.assign(static_cast<std::size_t>(dof), Matrix::Zero(parameters, parameters));
  rhs_ = Matrix::Zero(parameters, dof);
  target_squares_ = Vector::Zero(dof);
}

void NormalEquations::add(const MatrixCRef& regressor, const MatrixCRef& tau) {
  const Index m = tau.rows();
  const Index p = parameters();
  if (tau.cols() != dof_) throw_invalid("tau", std::to_string(dof_) + " columns", std::to_string(tau.cols()));
  if (regressor.rows() != m * dof_ || regressor.cols() != p) {
    throw_invalid("regressor", dims(m * dof_, p), dims(regressor.rows(), regressor.cols()));
  }
  if (!regressor.allFinite() || !tau.allFinite()) {
    throw_invalid("regressor and tau", "finite values", "NaN or Inf");
  }
  std::vector<Index> support;
  Matrix z, zz;
  for (int j = 0; j < dof_; ++j) {
    // Joint j's entries of column k: every N-th row from row j.
    const auto column = [&](Index k) {
      return Eigen::Map<const Vector, 0, Eigen::InnerStride<>>(regressor.data() + k * regressor.outerStride() + j, m,
                                                               Eigen::InnerStride<>(dof_));
    };
    // Joint j's rows of a serial chain's regressor are zero for the links
    // before j and the other joints' friction (3.7× fewer products at N = 7):
    // multiply only the columns that are not zero in this block.
    support.clear();
    for (Index k = 0; k < p; ++k) {
      if ((column(k).array() != 0.0).any()) support.push_back(k);
    }
    z.resize(m, static_cast<Index>(support.size()));
    for (std::size_t c = 0; c < support.size(); ++c) z.col(static_cast<Index>(c)) = column(support[c]);
    // ZᵀZ by a symmetric rank update (about 1.5× GEMM's rate at these sizes).
    zz.setZero(z.cols(), z.cols());
    zz.selfadjointView<Eigen::Lower>().rankUpdate(z.transpose());
    zz.triangularView<Eigen::StrictlyUpper>() = zz.transpose();
    Matrix& g = gram_[static_cast<std::size_t>(j)];
    g(support, support) += zz;
    rhs_.col(j)(support) += z.transpose() * tau.col(j);
    target_squares_(j) += tau.col(j).squaredNorm();
  }
  samples_ += m;
}

void NormalEquations::add(const NormalEquations& other) {
  if (other.dof_ != dof_ || other.parameters() != parameters()) {
    throw_invalid("normal equations", std::to_string(dof_) + " joints, " + std::to_string(parameters()) + " parameters",
                  std::to_string(other.dof_) + " joints, " + std::to_string(other.parameters()) + " parameters");
  }
  for (int j = 0; j < dof_; ++j) gram_[static_cast<std::size_t>(j)] += other.gram_[static_cast<std::size_t>(j)];
  rhs_ += other.rhs_;
  target_squares_ += other.target_squares_;
  samples_ += other.samples_;
}

LeastSquaresProblem NormalEquations::stacked(const VectorCRef& weights) const {
  const bool weighted = weights.size() > 0;
  if (weighted) {
    if (weights.size() != dof_) throw_invalid("weights", std::to_string(dof_) + " entries", std::to_string(weights.size()));
    for (Index j = 0; j < dof_; ++j) {
      if (!(weights(j) > 0.0) || !std::isfinite(weights(j))) {
        throw_invalid("weights", "finite values > 0", format_value(weights(j)));
      }
    }
  }
  LeastSquaresProblem q;
  q.gram = Matrix::Zero(parameters(), parameters());
  q.rhs = Vector::Zero(parameters());
  for (int j = 0; j < dof_; ++j) {
    const double w2 = weighted ? weights(j) * weights(j) : 1.0;
    q.gram += w2 * gram_[static_cast<std::size_t>(j)];
    q.rhs += w2 * rhs_.col(j);
    q.target_squares += w2 * target_squares_(j);
  }
  q.rows = samples_ * dof_;
  return q;
}

}  // namespace dynkern
