#pragma once
/// \file
/// Ridge least squares on the base parameters, with standard errors and the
/// condition number of the identification problem (docs/identification.md).
///
/// With W = Y_B the base regressor stacked over the data,
///
///     β̂ = (WᵀW + μ·s·I)⁻¹ (Wᵀτ + μ·s·β₀),   s = tr(WᵀW)/b,
///
/// μ = 0 being plain least squares. Standard errors are the square roots of
/// the diagonal of σ̂²·(WᵀW + μsI)⁻¹ WᵀW (WᵀW + μsI)⁻¹ — σ̂²·(WᵀW)⁻¹ at μ = 0 —
/// with σ̂² = ‖τ − Wβ̂‖² / (rows − b).

#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/types.hpp"
#include "dynkern/identification/normal_equations.hpp"

namespace dynkern {

/// Options of `fit_base_least_squares`.
struct BaseLeastSquaresOptions {
  /// μ ≥ 0, relative to the mean diagonal s of WᵀW (so it has no units).
  double ridge = 0.0;
  /// β₀, what the ridge pulls towards (b entries), or empty for 0 (plain ridge).
  Vector ridge_target;

  /// Throws `InvalidArgument` unless ridge is finite and ≥ 0 and the target
  /// is finite.
  void validate() const;
};

/// A least-squares fit on the base parameters.
struct BaseLeastSquares {
  Status status = Status::NotComputed;  ///< `Successful`, or why not (see `message`)
  std::string message;                  ///< empty on success
  Vector beta;                          ///< β̂ (b entries)
  Vector standard_errors;               ///< per entry of β̂ (NaN when rows ≤ b)
  double residual_variance = 0;         ///< σ̂² (NaN when rows ≤ b)
  double residual_sum_of_squares = 0;   ///< ‖τ − Wβ̂‖²
  /// cond₂(W D) with D scaling every column of W to unit norm: how well the
  /// data excite the base parameters, independent of their units (1 is
  /// perfect; ∞ when a base parameter is not excited at all).
  double condition_number = 0;
  /// cond₂(W) as it stands (units mixed).
  double condition_number_unscaled = 0;
};

/// Fits β̂ from the normal equations of the base regressor (`problem`:
/// WᵀW, Wᵀτ, τᵀτ, rows; b × b). Returns `Status::NotPositiveDefinite` with a
/// message naming the least-excited base parameter when WᵀW + μsI is
/// singular to working precision (cond > 1e15). Throws `InvalidArgument` for
/// invalid options or sizes. O(b³).
BaseLeastSquares fit_base_least_squares(const LeastSquaresProblem& problem, const BaseLeastSquaresOptions& options = {});

}  // namespace dynkern
