#pragma once
// A primal log-barrier interior-point method (Boyd & Vandenberghe, "Convex
// Optimization", §11.3, Algorithm 11.1) for
//
//     min ½(z − z_c)ᵀQ(z − z_c) + qᵀz   s.t.  S(z) = c + A·z ∈ int 𝒦,
//
// 𝒦 = (4 × 4 PSD blocks, packed as in admm.hpp) × (scalars ≥ 0): Newton's
// method on t·f(z) − Σ log det S_i(z) − Σ log s_k(z) for t = t₀, μt, μ²t, …,
// until the duality-gap bound ν/t (ν = 4·blocks + scalars) is below the
// target. Every iterate is strictly feasible. The quadratic is written about
// a centre z_c (for least squares, the unconstrained optimum) so that its
// values carry no cancellation: ½‖Wx − τ‖² itself is a small difference of
// large numbers near the optimum. Used where ADMM is slow: the
// existence test of a consistent completion (phase I) and the constrained
// least squares (docs/identification.md). Private to src/identification/.

#include <limits>

#include "dynkern/core/types.hpp"

namespace dynkern::detail {

struct BarrierProblem {
  Matrix hessian;  // Q (n × n), positive semi-definite
  Vector centre;   // z_c (n)
  Vector linear;   // q (n)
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

// Stalled: Newton could make no more progress (rounding) before the target;
// `gap` says how far it got.
enum class BarrierOutcome { Converged, FoundFeasible, ProvedInfeasible, Stalled, MaxSteps, NumericalIssue };

struct BarrierResult {
  BarrierOutcome outcome = BarrierOutcome::MaxSteps;
  Vector z;
  Index newton_steps = 0;
  double gap = std::numeric_limits<double>::infinity();  // ν/t of the last centring
};

/// Whether S(z) is strictly inside 𝒦.
bool strictly_feasible(const BarrierProblem& problem, const VectorCRef& z);

/// Runs the barrier method from a strictly feasible z_start.
BarrierResult solve_barrier(const BarrierProblem& problem, const VectorCRef& z_start, const BarrierSettings& settings);

}  // namespace dynkern::detail
