#include "dynkern/identification/least_squares.hpp"
#include "core/numbers.hpp"
#include "core/symmetric_eigen.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

namespace dynkern {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Beyond this the solve has no correct digit left.
constexpr double kSingularCondition = 1e15;

// λ_max/λ_min of a symmetric positive semi-definite matrix (∞ when singular).
double eigenvalue_ratio(const Vector& eigenvalues) {
  const double hi = eigenvalues.maxCoeff(), lo = eigenvalues.minCoeff();
  return hi > 0.0 && lo > 0.0 ? hi / lo : kInf;
}

}  // namespace

void BaseLeastSquaresOptions::validate() const {
  if (!(ridge >= 0.0) || !std::isfinite(ridge)) throw_invalid("ridge", "a finite value >= 0", format_value(ridge));
  if (!ridge_target.allFinite()) throw_invalid("ridge_target", "finite values", "NaN or Inf");
}

BaseLeastSquares fit_base_least_squares(const LeastSquaresProblem& problem, const BaseLeastSquaresOptions& options) {
  options.validate();
  problem.validate();
  const Index b = problem.parameters();
  if (b < 1) throw_invalid("base parameters", ">= 1", "0");
  if (options.ridge_target.size() != 0 && options.ridge_target.size() != b) {
    throw_invalid("ridge_target", std::to_string(b) + " entries (or none)", std::to_string(options.ridge_target.size()));
  }
  BaseLeastSquares fit;
  const Matrix& g = problem.gram;
  // Jacobi equilibration D = diag(WᵀW)^(-1/2): the condition number then
  // measures excitation, not units, and the solve is better conditioned.
  Vector d(b);
  for (Index k = 0; k < b; ++k) d(k) = g(k, k) > 0.0 ? 1.0 / std::sqrt(g(k, k)) : 1.0;
  const Matrix ge = d.asDiagonal() * g * d.asDiagonal();
  // cond₂(W) = sqrt(cond₂(WᵀW)).
  fit.condition_number = std::sqrt(eigenvalue_ratio(detail::symmetric_eigen<Matrix>(ge, false).values));
  fit.condition_number_unscaled = std::sqrt(eigenvalue_ratio(detail::symmetric_eigen<Matrix>(g, false).values));

  const double s = g.trace() > 0.0 ? g.trace() / static_cast<double>(b) : 1.0;
  const double mu = options.ridge * s;
  Matrix a = g;
  a.diagonal().array() += mu;
  Vector rhs = problem.rhs;
  if (mu > 0.0 && options.ridge_target.size() == b) rhs += mu * options.ridge_target;
  const Matrix ae = d.asDiagonal() * a * d.asDiagonal();
  const detail::SymmetricEigen<Matrix> eig_a = detail::symmetric_eigen<Matrix>(ae);
  const double cond_a = eigenvalue_ratio(eig_a.values);
  if (!(cond_a <= kSingularCondition)) {
    Index worst = 0;
    eig_a.vectors.col(0).cwiseAbs().maxCoeff(&worst);
    fit.status = Status::NotPositiveDefinite;
    fit.message = "the data do not excite base parameter " + std::to_string(worst + 1) +
                  " (normal matrix condition number " + format_value(cond_a) +
                  "): use more varied motion, or a ridge";
    return fit;
  }
  const Eigen::LDLT<Matrix> ldlt(ae);
  fit.beta = d.asDiagonal() * ldlt.solve(d.asDiagonal() * rhs);
  fit.residual_sum_of_squares = problem.residual_sum_of_squares(fit.beta);
  if (problem.rows > b) {
    fit.residual_variance = fit.residual_sum_of_squares / static_cast<double>(problem.rows - b);
    // Cov(β̂) = σ̂² A⁻¹ WᵀW A⁻¹ (= σ̂² (WᵀW)⁻¹ at μ = 0), in equilibrated form.
    const Matrix ainv_e = ldlt.solve(Matrix::Identity(b, b));
    const Matrix cov_e = ainv_e * ge * ainv_e;
    fit.standard_errors = (fit.residual_variance * cov_e.diagonal().array()).sqrt().matrix().cwiseProduct(d);
  } else {
    fit.residual_variance = kNaN;
    fit.standard_errors = Vector::Constant(b, kNaN);
  }
  fit.status = fit.beta.allFinite() ? Status::Successful : Status::NumericalIssue;
  if (fit.status != Status::Successful) fit.message = "non-finite base parameters";
  return fit;
}

}  // namespace dynkern
