#pragma once
// A primal log-barrier interior-point method (Boyd & Vandenberghe, "Convex
// Optimization", §11.3, Algorithm 11.1) for
//
//     min ½zᵀQz − qᵀz   s.t.  S(z) = c + A·z ∈ int 𝒦,
//
// 𝒦 = (4 × 4 PSD blocks, packed as in admm.hpp) × (scalars ≥ 0): Newton's
// method on t·f(z) − Σ log det S_i(z) − Σ log s_k(z) for t = t₀, μt, μ²t, …,
// until the duality-gap bound ν/t (ν = 4·blocks + scalars) is below the
// target. Every iterate is strictly feasible. Used where ADMM is slow: the
// existence test of a consistent completion (phase I) and the constrained
// least squares (docs/identification.md). Private to src/identification/.

#include "dynkern/core/types.hpp"

namespace dynkern::detail {

struct BarrierProblem {
  Matrix hessian;  // Q (n × n), positive semi-definite
  Vector linear;   // q
  Matrix a;        // A (m × n), m = 10·blocks + scalars
  Vector c;        // c (m)
  Index blocks = 0;
  Index scalars = 0;
};

struct BarrierSettings {
  double gap = 1e-12;      // stop when ν/t ≤ gap (objective units)
  int max_newton = 3000;   // Newton steps in all
  // Phase I: the last variable is a shift σ; stop as soon as an iterate has
  // σ ≤ -stop_below (a strictly feasible point of the unshifted problem), or
  // when σ − ν/t > 0 proves the minimum of σ positive.
  bool phase_one = false;
  double stop_below = 0.0;
};

enum class BarrierOutcome { Converged, FoundFeasible, ProvedInfeasible, MaxSteps, NumericalIssue };

struct BarrierResult {
  BarrierOutcome outcome = BarrierOutcome::MaxSteps;
  Vector z;
  Index newton_steps = 0;
};

/// Whether S(z) is strictly inside 𝒦.
bool strictly_feasible(const BarrierProblem& problem, const VectorCRef& z);

/// Runs the barrier method from a strictly feasible z_start.
BarrierResult solve_barrier(const BarrierProblem& problem, const VectorCRef& z_start, const BarrierSettings& settings);

}  // namespace dynkern::detail
