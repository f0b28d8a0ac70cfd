#pragma once
// The two halves of the physically consistent fit (docs/identification.md):
// a consistent completion of the least-squares base parameters (ADMM, with a
// barrier phase I deciding when ADMM does not converge), and the
// constrained least squares when none exists (barrier method). Private to
// src/identification/.

#include "dynkern/core/error.hpp"
#include "dynkern/identification/base_parameters.hpp"
#include "dynkern/identification/normal_equations.hpp"
#include "dynkern/identification/parameter_fit.hpp"
#include "identification/admm.hpp"
#include "identification/boundary.hpp"

namespace dynkern::detail {

// What both halves share: the map M of parameters to scaled pseudo-inertias
// and non-negative entries, the metric H₂ = MᵀM (+ identity on the entries M
// does not see) and the reference π_ref the completion stays close to.
struct ConsistencyGeometry {
  ConstraintMap map;
  Matrix m;
  Matrix metric;
  Vector reference;
  // Per link, the largest eigenvalue of its projected scaled pseudo-inertia
  // at the closest point of the affine set (floored): the scale of margins
  // and starting points.
  std::vector<double> link_size;
};

ConsistencyGeometry make_geometry(const ParameterLayout& layout, const ParameterFitOptions& options);

// {π : E·π = β} as π₀ + N·w (π₀ = β on B, 0 on D; N = base.null_space()).
struct AffineSet {
  Vector x0;
  Matrix basis;
};

AffineSet affine_set(const BaseParameters& base, const Vector& beta);

// argmin over the affine set of ½(π − π_ref)ᵀH₂(π − π_ref); also sets
// geometry.link_size from it.
Vector closest_point(ConsistencyGeometry& geometry, const AffineSet& set);

// The least-squares objective of the fit in the base parameters (A = the
// base columns' normal matrix plus the ridge).
BaseObjective base_objective(const LeastSquaresProblem& problem, const BaseParameters& base, const Vector& beta,
                             double ridge);

struct Completion {
  Status status = Status::Successful;
  bool found = false;  // a consistent point of the affine set (to rounding, see
                       // on_boundary)
  Vector parameters;   // that point (when found)
  // Found by the boundary step: consistent, on (within 1e-12 of) a face of
  // the cone, its base parameters β̂ to a relative 1e-10 in the objective's
  // metric; `active` equations held.
  bool on_boundary = false;
  Index active = 0;
  Index admm_iterations = 0;
  Index newton_steps = 0;
};

Completion consistent_completion(const ConsistencyGeometry& geometry, const AffineSet& set, const Vector& closest,
                                 const ConsistencyOptions& options, const BaseObjective& objective);

struct Constrained {
  Status status = Status::Successful;
  Vector parameters;  // consistent (strictly, unless polished onto a face)
  Index newton_steps = 0;
  Index active = 0;  // equations of the face the boundary step polished onto (0:
                     // the barrier's point)
};

// min ½πᵀGπ − rᵀπ + ½μs‖Eπ − β₀‖² over consistent π (plus a tie-break of
// relative weight 1e-10 towards the reference along directions the data do
// not see).
Constrained constrained_least_squares(const LeastSquaresProblem& problem, const BaseParameters& base,
                                      const ConsistencyGeometry& geometry, const ParameterFitOptions& options,
                                      const BaseObjective& objective);

}  // namespace dynkern::detail
