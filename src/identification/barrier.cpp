#include "identification/barrier.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "identification/packing.hpp"
#include "core/numbers.hpp"

namespace dynkern::detail {

namespace {

constexpr double kGrowth = 20.0;          // μ, t ← μ·t per outer step
// λ²/2 at which Newton stops centering: the central-path bound ν/t then holds
// to a factor 1 + O(λ); at large t rounding keeps λ² near 1e-8 (measured).
constexpr double kCentered = 1e-7;
constexpr int kMaxCentering = 50;         // Newton steps per t at most
constexpr double kArmijo = 0.25;          // sufficient-decrease fraction
constexpr int kMaxHalvings = 80;

Index degree(const BarrierProblem& p) { return 4 * p.blocks + p.scalars; }

// −Σ log det S_i − Σ log s_k at S, +∞ outside the interior.
double barrier_value(const BarrierProblem& p, const Vector& s) {
  double value = 0.0;
  for (Index i = 0; i < p.blocks; ++i) {
    const Eigen::LLT<Eigen::Matrix4d> llt(unpack(s.data() + kPacked * i));
    if (llt.info() != Eigen::Success) return kInf;
    const Eigen::Vector4d d = llt.matrixLLT().diagonal();
    if (!(d.minCoeff() > 0.0)) return kInf;
    value -= 2.0 * d.array().log().sum();
  }
  for (Index k = 0; k < p.scalars; ++k) {
    const double v = s(kPacked * p.blocks + k);
    if (!(v > 0.0)) return kInf;
    value -= std::log(v);
  }
  return value;
}

double objective(const BarrierProblem& p, const Vector& z) {
  const Vector d = z - p.centre;
  return 0.5 * d.dot(p.hessian * d) + p.linear.dot(z);
}

Vector objective_gradient(const BarrierProblem& p, const Vector& z) { return p.hessian * (z - p.centre) + p.linear; }

// Gradient and Hessian of the barrier with respect to S: d/dS_k (−log det J)
// = −tr(J⁻¹E_k) = −pack(J⁻¹)_k and ∂²/∂S_k∂S_l = tr(J⁻¹E_kJ⁻¹E_l)
// = pack(J⁻¹E_kJ⁻¹)_l, E_k the unit symmetric matrix of packed entry k.
void barrier_derivatives(const BarrierProblem& p, const Vector& s, Vector& grad, Matrix& hess) {
  const Index m = s.size();
  grad.setZero(m);
  hess.setZero(m, m);
  for (Index i = 0; i < p.blocks; ++i) {
    const Index r = kPacked * i;
    const Eigen::Matrix4d inv = unpack(s.data() + r).inverse();
    pack(-inv, grad.data() + r);
    for (int k = 0; k < kPacked; ++k) {
      double unit[kPacked] = {};
      unit[k] = 1.0;
      const Eigen::Matrix4d e = unpack(unit);
      pack(inv * e * inv, hess.col(r + k).data() + r);
    }
  }
  for (Index k = 0; k < p.scalars; ++k) {
    const Index r = kPacked * p.blocks + k;
    grad(r) = -1.0 / s(r);
    hess(r, r) = 1.0 / (s(r) * s(r));
  }
}

}  // namespace

bool strictly_feasible(const BarrierProblem& problem, const VectorCRef& z) {
  const Vector s = problem.c + problem.a * z;
  return std::isfinite(barrier_value(problem, s));
}

BarrierResult solve_barrier(const BarrierProblem& p, const VectorCRef& z_start, const BarrierSettings& settings) {
  BarrierResult result;
  result.z = z_start;
  Vector& z = result.z;
  const double nu = static_cast<double>(degree(p));
  Vector s = p.c + p.a * z;
  if (!std::isfinite(barrier_value(p, s))) {
    result.outcome = BarrierOutcome::NumericalIssue;
    return result;
  }
  // t₀ balances the objective's gradient against the barrier's (Boyd &
  // Vandenberghe §11.3.1): the t minimising ‖t·∇f + ∇φ‖.
  Vector gs;
  Matrix hs;
  barrier_derivatives(p, s, gs, hs);
  const Vector gf = objective_gradient(p, z);
  const Vector gphi = p.a.transpose() * gs;
  double t = gf.squaredNorm() > 0.0 ? -gf.dot(gphi) / gf.squaredNorm() : 1.0;
  if (!(t > 0.0) || !std::isfinite(t)) t = gf.norm() > 0.0 ? gphi.norm() / gf.norm() : 1.0;
  if (!(t > 0.0) || !std::isfinite(t)) t = 1.0;

  const Index sigma = z.size() - 1;  // phase I's shift
  while (true) {
    for (int k = 0; k < kMaxCentering; ++k) {  // centering: Newton on ψ = t·f + φ
      if (result.newton_steps >= settings.max_newton) {
        result.outcome = BarrierOutcome::MaxSteps;
        return result;
      }
      s = p.c + p.a * z;
      barrier_derivatives(p, s, gs, hs);
      const Vector g = t * objective_gradient(p, z) + p.a.transpose() * gs;
      Matrix h = t * p.hessian + p.a.transpose() * hs * p.a;
      // A relative 1e-14 jitter keeps directions neither term sees (if any)
      // from making the Newton matrix singular; it changes no solution.
      h.diagonal().array() += 1e-14 * h.trace() / static_cast<double>(h.rows());
      const Eigen::LDLT<Matrix> ldlt(h);
      const Vector step = -ldlt.solve(g);
      if (ldlt.info() != Eigen::Success || !step.allFinite()) {
        // Past the first centring this is the Newton matrix's rounding limit.
        result.outcome = result.newton_steps > 0 ? BarrierOutcome::Stalled : BarrierOutcome::NumericalIssue;
        return result;
      }
      const double decrement = -g.dot(step);
      const double psi = t * objective(p, z) + barrier_value(p, s);
      // Centred, or at the rounding level of ψ itself.
      if (decrement / 2.0 <= std::max(kCentered, 1e-13 * std::abs(psi))) break;
      double alpha = 1.0;
      int halvings = 0;
      for (; halvings < kMaxHalvings; ++halvings, alpha *= 0.5) {
        const Vector trial = z + alpha * step;
        const double value = t * objective(p, trial) + barrier_value(p, p.c + p.a * trial);
        if (value <= psi - kArmijo * alpha * decrement) break;
      }
      ++result.newton_steps;
      if (halvings == kMaxHalvings) break;  // no progress at this t: rounding level, move on
      z += alpha * step;
      if (settings.phase_one && z(sigma) <= -settings.stop_below) {
        result.outcome = BarrierOutcome::FoundFeasible;
        return result;
      }
    }
    result.gap = nu / t;
    // On the central path f(z) − f* ≤ ν/t (§11.2.2).
    if (settings.phase_one && z(sigma) - nu / t > 0.0) {
      result.outcome = BarrierOutcome::ProvedInfeasible;
      return result;
    }
    if (nu / t <= settings.gap) {
      result.outcome = BarrierOutcome::Converged;
      return result;
    }
    t *= kGrowth;
  }
}

}  // namespace dynkern::detail
