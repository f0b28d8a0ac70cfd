#include "dynkern/identification/base_parameters.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dynkern/core/error.hpp"

namespace dynkern {

void BaseParameterOptions::validate() const {
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    throw_invalid("rank_tolerance", "a value in (0, 1)", format_value(rank_tolerance));
  }
}

Matrix BaseParameters::combination() const {
  Matrix e = Matrix::Zero(rank(), parameters);
  for (Index i = 0; i < rank(); ++i) e(i, independent[static_cast<std::size_t>(i)]) = 1.0;
  for (Index k = 0; k < static_cast<Index>(dependent.size()); ++k) {
    e.col(dependent[static_cast<std::size_t>(k)]) = dependency.col(k);
  }
  return e;
}

Matrix BaseParameters::null_space() const {
  const Index d = static_cast<Index>(dependent.size());
  Matrix n = Matrix::Zero(parameters, d);
  for (Index i = 0; i < rank(); ++i) n.row(independent[static_cast<std::size_t>(i)]) = -dependency.row(i);
  for (Index k = 0; k < d; ++k) n(dependent[static_cast<std::size_t>(k)], k) = 1.0;
  return n;
}

Vector BaseParameters::base_values(const VectorCRef& pi) const {
  if (pi.size() != parameters) {
    throw_invalid("parameters", std::to_string(parameters) + " entries", std::to_string(pi.size()));
  }
  Vector beta = pi(independent);
  if (!dependent.empty()) beta.noalias() += dependency * pi(dependent);
  return beta;
}

std::vector<std::string> BaseParameters::describe(const std::vector<std::string>& names, double drop) const {
  if (static_cast<Index>(names.size()) != parameters) {
    throw_invalid("names", std::to_string(parameters) + " entries", std::to_string(names.size()));
  }
  std::vector<std::string> lines;
  for (Index i = 0; i < rank(); ++i) {
    const Index bi = independent[static_cast<std::size_t>(i)];
    // Coefficient of π_Dk in β_i as it weighs in the torques: K_ik·‖Y_Bi‖/‖Y_Dk‖.
    const auto scaled = [&](Index k) {
      const double nd = column_norms(dependent[static_cast<std::size_t>(k)]);
      return nd > 0.0 ? std::abs(dependency(i, k)) * column_norms(bi) / nd : 0.0;
    };
    double largest = 1.0;
    for (Index k = 0; k < dependency.cols(); ++k) largest = std::max(largest, scaled(k));
    std::string line = "beta" + std::to_string(i + 1) + " = " + names[static_cast<std::size_t>(bi)];
    for (Index k = 0; k < dependency.cols(); ++k) {
      if (!(scaled(k) > drop * largest)) continue;
      const double c = dependency(i, k);
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, " %c %.6g*", c < 0 ? '-' : '+', std::abs(c));
      line += buffer + names[static_cast<std::size_t>(dependent[static_cast<std::size_t>(k)])];
    }
    lines.push_back(line);
  }
  return lines;
}

BaseParameters find_base_parameters(const MatrixCRef& stacked_regressor, const BaseParameterOptions& options) {
  options.validate();
  const Index rows = stacked_regressor.rows(), p = stacked_regressor.cols();
  if (rows < 1 || p < 1) {
    throw_invalid("stacked regressor", "a non-empty matrix", std::to_string(rows) + " x " + std::to_string(p));
  }
  if (!stacked_regressor.allFinite()) throw_invalid("stacked regressor", "finite entries", "NaN or Inf");

  BaseParameters base;
  base.parameters = p;
  base.rank_tolerance = options.rank_tolerance;
  base.column_norms = stacked_regressor.colwise().norm().transpose();
  // Unit-norm columns: the pivoting and the tolerance then do not depend on
  // the parameters' units (kg against kg·m²). A column below the tolerance
  // relative to the largest is zero up to rounding (a structural zero such as
  // m·c_z of a link whose axes are computed with cos(π/2) ≈ 6e-17): scaled up
  // it would look independent, so it is set to zero.
  const double largest = base.column_norms.maxCoeff();
  Vector inv_norm(p);
  for (Index k = 0; k < p; ++k) {
    inv_norm(k) = base.column_norms(k) > options.rank_tolerance * largest ? 1.0 / base.column_norms(k) : 0.0;
  }
  const Matrix scaled = stacked_regressor * inv_norm.asDiagonal();
  Eigen::ColPivHouseholderQR<Matrix> qr(scaled);
  const Matrix& r = qr.matrixR();
  const Index diag = std::min(rows, p);
  const double r11 = diag > 0 ? std::abs(r(0, 0)) : 0.0;
  base.pivots.resize(diag);
  Index rank = 0;
  for (Index k = 0; k < diag; ++k) {
    base.pivots(k) = r11 > 0.0 ? std::abs(r(k, k)) / r11 : 0.0;
    if (r11 > 0.0 && base.pivots(k) > options.rank_tolerance && rank == k) ++rank;
  }

  // Pivot order: the first `rank` columns are independent; K̃ = R11⁻¹ R12 on
  // the scaled columns, then reordered ascending and unscaled.
  const auto& perm = qr.colsPermutation().indices();
  std::vector<Index> piv_b(perm.data(), perm.data() + rank), piv_d(perm.data() + rank, perm.data() + p);
  Matrix k_scaled = Matrix::Zero(rank, p - rank);
  if (rank > 0 && p > rank) {
    k_scaled = r.topLeftCorner(rank, rank).triangularView<Eigen::Upper>().solve(r.topRightCorner(rank, p - rank));
  }
  base.independent = piv_b;
  base.dependent = piv_d;
  std::sort(base.independent.begin(), base.independent.end());
  std::sort(base.dependent.begin(), base.dependent.end());
  std::vector<Index> row_of(static_cast<std::size_t>(p)), col_of(static_cast<std::size_t>(p));
  for (Index i = 0; i < rank; ++i) row_of[static_cast<std::size_t>(piv_b[static_cast<std::size_t>(i)])] = i;
  for (Index k = 0; k < p - rank; ++k) col_of[static_cast<std::size_t>(piv_d[static_cast<std::size_t>(k)])] = k;
  base.dependency.resize(rank, p - rank);
  for (Index i = 0; i < rank; ++i) {
    const Index bi = base.independent[static_cast<std::size_t>(i)];
    for (Index k = 0; k < p - rank; ++k) {
      const Index dk = base.dependent[static_cast<std::size_t>(k)];
      // Y_D D_D = Y_B D_B K̃  ⇒  K = D_B K̃ D_D⁻¹ with D = diag(1/‖column‖).
      base.dependency(i, k) =
          inv_norm(dk) > 0.0
              ? k_scaled(row_of[static_cast<std::size_t>(bi)], col_of[static_cast<std::size_t>(dk)]) * inv_norm(bi) /
                    inv_norm(dk)
              : 0.0;
    }
  }
  return base;
}

}  // namespace dynkern
