#pragma once
// ADMM for a convex quadratic over an affine set intersected with the cone of
// physically consistent parameters (docs/identification.md, "The ADMM"):
//
//     min ½xᵀHx − qᵀx   s.t.  x = x₀ + N·w,   M·x ∈ 𝒦,
//
// with M·x stacking every link's scaled pseudo-inertia T·J(π_i)·T
// (T = diag(1/L, 1/L, 1/L, 1)) as a 10-vector whose Euclidean norm is the
// Frobenius norm, then the entries that must be ≥ 0 (viscous and Coulomb
// friction); 𝒦 = {J̃_i ⪰ ε_i·I} × {≥ 0}. Splitting s = M·x (Boyd et al. 2011,
// §5), the x-step is one solve with a factored d × d matrix and the s-step
// the projection onto 𝒦: one 4 × 4 eigen-decomposition per link with the
// eigenvalues clamped at ε_i. Private to src/identification/.

#include <array>
#include <vector>

#include "dynkern/core/types.hpp"

namespace dynkern::detail {

/// Where each link's 10 standard parameters and the non-negative entries sit
/// in x, and the length scale L (m) of the pseudo-inertia's scaling.
struct ConstraintMap {
  Index parameters = 0;
  std::vector<std::array<Index, 10>> links;
  std::vector<Index> nonnegative;
  double length_scale = 1.0;

  /// 10 per link + one per non-negative entry.
  Index rows() const { return 10 * static_cast<Index>(links.size()) + static_cast<Index>(nonnegative.size()); }
  /// M, rows() × parameters.
  Matrix matrix() const;
  /// Writes the parameters whose image is s (inverse of M on the links and
  /// the non-negative entries) into x, leaving x's other entries alone.
  void assign_from_image(const VectorCRef& s, Eigen::Ref<Vector> x) const;
};

/// 𝒦 with its per-link margins ε_i.
struct ConsistentCone {
  Index links = 0;
  Index nonnegative = 0;
  std::vector<double> margin;

  /// Projects v (rows() entries) onto 𝒦 in place.
  void project(Eigen::Ref<Vector> v) const;
  /// The smallest eigenvalue of link i's block of v (as a 4 × 4 matrix).
  double min_eigenvalue(const VectorCRef& v, Index link) const;
  /// The largest eigenvalue of link i's block.
  double max_eigenvalue(const VectorCRef& v, Index link) const;
  /// Whether v is in the closed cone without margin (λ_min ≥ 0, entries ≥ 0).
  bool contains(const VectorCRef& v) const;
};

struct AdmmProblem {
  Matrix hessian;  // H (p × p), positive definite on range(N) together with ρMᵀM
  Vector linear;   // q
  Vector x0;       // a point of the affine set (p)
  Matrix basis;    // N (p × d)
};

struct AdmmSettings {
  int max_iterations = 20000;
  double tolerance = 1e-9;        // relative primal and dual residual
  bool require_x_in_cone = false;  // converged only once M·x itself lies in 𝒦 (no margin)
};

enum class AdmmOutcome { Converged, MaxIterations, NumericalIssue };

struct AdmmResult {
  AdmmOutcome outcome = AdmmOutcome::MaxIterations;
  Vector x;  // in the affine set (to rounding)
  Vector s;  // in 𝒦
  Index iterations = 0;
  bool x_in_cone = false;
};

/// Runs ADMM from s = Π(M·x_start), u = 0. Deterministic, single-threaded.
AdmmResult solve_admm(const AdmmProblem& problem, const Matrix& m, const ConsistentCone& cone, const VectorCRef& x_start,
                      const AdmmSettings& settings);

}  // namespace dynkern::detail
