#pragma once
/// \file
/// Identification of the parameters π of τ = Y π from accumulated normal
/// equations: least squares on the base parameters, then, by default, a
/// physically consistent completion (docs/identification.md).
///
/// Physical consistency (Wensing, Kim & Slotine 2017, RA-L 3(1)): every
/// link's pseudo-inertia J_i ⪰ 0 (a convex LMI), viscous and Coulomb
/// friction ≥ 0. The fit keeps the least-squares predictions exactly whenever
/// it can:
///
/// 1. β̂ = least squares (ridge optional) on the base parameters;
/// 2. completion: a consistent π with E·π = β̂ exactly, the closest to the
///    reference (the nominal parameters, or 0) in the metric of the scaled
///    pseudo-inertias, by ADMM on the affine set π = π₀ + N·w (N the
///    unidentifiable directions) — the constraint acts only through the
///    directions the data cannot see, so the predictions Y·π equal Y_B·β̂ to
///    rounding. When ADMM has not reached a consistent point within its iterations, a
///    barrier method's phase I on the same affine set decides: it finds a
///    strictly consistent point (then refined towards the reference, every
///    iterate in the affine set) or proves that none exists. Before phase I,
///    the boundary step: when the data fix a friction coefficient at 0 or a
///    pseudo-inertia singular, least squares returns them to rounding and
///    only a point on the boundary completes β̂; the face of the cone ADMM's
///    projection clamps at is solved exactly (equality-constrained least
///    squares) and accepted when consistent with predictions within 1e-10
///    of the least-squares ones, relative;
/// 3. only if no consistent completion exists: the constrained least
///    squares min ‖Yπ − τ‖² over consistent π, by a log-det barrier method
///    on the p × p normal matrix, then polished onto the face its binding
///    constraints span (solved exactly, kept when consistent and no worse);
///    the predictions then move.

#include <array>
#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/types.hpp"
#include "dynkern/identification/base_parameters.hpp"
#include "dynkern/identification/least_squares.hpp"
#include "dynkern/identification/normal_equations.hpp"
#include "dynkern/identification/parameters.hpp"

namespace dynkern {

/// Where the physical constraints act in a parameter vector of p entries.
struct ParameterLayout {
  Index parameters = 0;  ///< p
  /// Per link, the indices of its 10 standard parameters (order of π_i).
  std::vector<std::array<Index, kLinkParameters>> links;
  /// Indices that must be ≥ 0 (viscous and Coulomb coefficients).
  std::vector<Index> nonnegative;
  /// p names, for reports.
  std::vector<std::string> names;

  /// The layout of the columns `terms.columns(dof)` of the standard layout
  /// (parameter k of the result is π[terms.columns(dof)[k]]). O(N).
  static ParameterLayout standard(int dof, const MeanTerms& terms);
  /// Throws `InvalidArgument` unless every index is in 0 … p−1, used at most
  /// once, and there are p names.
  void validate() const;
};

/// `--mean-consistency`.
enum class MeanConsistency {
  Physical,  ///< a physically consistent π (the default)
  None,      ///< least squares only; π the base parameters' completion closest to the reference
};

/// Settings of the consistent fit (its ADMM; the barrier method's targets
/// are fixed, docs/identification.md).
struct ConsistencyOptions {
  int max_iterations = 5000;  ///< ADMM iterations of the completion before phase I decides, ≥ 1
  /// Relative primal and dual residual at which ADMM stops, in (0, 1).
  double tolerance = 1e-9;
  /// Margin ε_i of the completion, relative to the size of link i's scaled
  /// pseudo-inertia: ADMM works on J̃_i ⪰ ε_i·I, so that its iterate in the
  /// affine set is strictly consistent once the residual is below ε_i.
  /// In (0, 0.1).
  double margin = 1e-7;
  /// Length scale L (m) of the pseudo-inertias' scaling T·J·T,
  /// T = diag(1/L, 1/L, 1/L, 1) (> 0): about a link's size makes the ADMM
  /// metric weigh masses, first and second moments alike.
  double length_scale = 1.0;

  /// Throws `InvalidArgument` naming the field unless the conditions hold.
  void validate() const;
};

/// Options of `fit_parameters`.
struct ParameterFitOptions {
  MeanConsistency consistency = MeanConsistency::Physical;
  /// Ridge μ ≥ 0 on the base parameters (relative, see `BaseLeastSquaresOptions`),
  /// towards E·nominal when `nominal` is given, towards 0 otherwise.
  double ridge = 0.0;
  /// Nominal parameters (p entries, e.g. a URDF's), or empty: the
  /// reference of the completion and the target of the ridge.
  Vector nominal;
  ConsistencyOptions admm;

  /// Throws `InvalidArgument` naming the field unless valid.
  void validate() const;
};

/// How the consistent fit ended.
enum class ConsistencyOutcome {
  NotRequested,  ///< `MeanConsistency::None`
  /// a consistent π with the least-squares predictions (to rounding; within
  /// 1e-10 relative when the boundary step found it)
  Completion,
  Constrained,   ///< no consistent completion: constrained least squares (predictions moved)
};

/// The identified parameters.
struct ParameterFit {
  Status status = Status::NotComputed;  ///< `Successful` or why not
  std::string message;                  ///< empty on success
  Vector parameters;                    ///< π (p entries)
  Vector base_values;                   ///< E·π (= least_squares.beta for a completion, to rounding)
  BaseLeastSquares least_squares;       ///< β̂ with standard errors and condition numbers
  ConsistencyOutcome outcome = ConsistencyOutcome::NotRequested;
  Index iterations = 0;                 ///< ADMM iterations of the completion
  Index newton_steps = 0;               ///< Newton steps of the barrier method (phase I, constrained fit)
  /// Scalar equations of the face of the constraint set the boundary step
  /// held (friction coefficients at 0, singular directions of pseudo-
  /// inertias); 0 when the result is strictly inside.
  Index active_constraints = 0;
  /// Per link: the smallest eigenvalue of J(π_i), and whether J(π_i) ⪰ 0.
  Vector link_min_eigenvalue;
  std::vector<bool> link_consistent;
  /// Per non-negative entry of the layout: whether π there is ≥ 0.
  std::vector<bool> nonnegative_satisfied;
  double residual_sum_of_squares = 0;  ///< ‖τ − Yπ‖² of `parameters`
};

/// Fits π from the normal equations `problem` (p unknowns, e.g.
/// `NormalEquations::stacked()` restricted to the used columns, or a
/// kernel model's Schur complement), the base parameters `base` of the same
/// p columns and the constraint `layout`. Returns a non-successful status
/// (with `message`) when the base parameters are not excited by the data or
/// ADMM breaks down; a constrained fit that does not reach its tolerance is
/// `NotConverging` with its last, consistent, iterate. Throws
/// `InvalidArgument` for mismatched sizes or invalid options.
/// O(p³ + iterations·(p² + links·4³)).
ParameterFit fit_parameters(const LeastSquaresProblem& problem, const BaseParameters& base, const ParameterLayout& layout,
                            const ParameterFitOptions& options = {});

}  // namespace dynkern
