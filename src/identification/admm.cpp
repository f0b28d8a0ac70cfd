#include "identification/admm.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/symmetric_eigen.hpp"
#include "identification/packing.hpp"

namespace dynkern::detail {

namespace {

constexpr int kCheckEvery = 10;

Eigen::Vector4d eigenvalues(const double* v) {
  return symmetric_eigen<Eigen::Matrix4d>(unpack(v), false).values;
}

}  // namespace

Matrix ConstraintMap::matrix() const {
  Matrix m = Matrix::Zero(rows(), parameters);
  const double l1 = 1.0 / length_scale, l2 = l1 * l1;
  for (std::size_t i = 0; i < links.size(); ++i) {
    const auto& k = links[i];  // m, hx, hy, hz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz
    const Index r = 10 * static_cast<Index>(i);
    // Σ̃ = (½ tr(I)·1 − I)/L², the packed off-diagonals times √2.
    m(r + 0, k[4]) = -0.5 * l2, m(r + 0, k[7]) = 0.5 * l2, m(r + 0, k[9]) = 0.5 * l2;
    m(r + 1, k[4]) = 0.5 * l2, m(r + 1, k[7]) = -0.5 * l2, m(r + 1, k[9]) = 0.5 * l2;
    m(r + 2, k[4]) = 0.5 * l2, m(r + 2, k[7]) = 0.5 * l2, m(r + 2, k[9]) = -0.5 * l2;
    m(r + 3, k[0]) = 1.0;
    m(r + 4, k[5]) = -kSqrt2 * l2;
    m(r + 5, k[6]) = -kSqrt2 * l2;
    m(r + 6, k[8]) = -kSqrt2 * l2;
    m(r + 7, k[1]) = kSqrt2 * l1;
    m(r + 8, k[2]) = kSqrt2 * l1;
    m(r + 9, k[3]) = kSqrt2 * l1;
  }
  const Index r0 = 10 * static_cast<Index>(links.size());
  for (std::size_t f = 0; f < nonnegative.size(); ++f) m(r0 + static_cast<Index>(f), nonnegative[f]) = 1.0;
  return m;
}

void ConstraintMap::assign_from_image(const VectorCRef& s, Eigen::Ref<Vector> x) const {
  const double l = length_scale, l2 = l * l;
  for (std::size_t i = 0; i < links.size(); ++i) {
    const auto& k = links[i];
    const double* v = s.data() + 10 * static_cast<Index>(i);
    const double sxx = l2 * v[0], syy = l2 * v[1], szz = l2 * v[2];
    x(k[0]) = v[3];
    x(k[1]) = l * v[7] / kSqrt2;
    x(k[2]) = l * v[8] / kSqrt2;
    x(k[3]) = l * v[9] / kSqrt2;
    // I = tr(Σ)·1 − Σ.
    x(k[4]) = syy + szz;
    x(k[5]) = -l2 * v[4] / kSqrt2;
    x(k[6]) = -l2 * v[5] / kSqrt2;
    x(k[7]) = sxx + szz;
    x(k[8]) = -l2 * v[6] / kSqrt2;
    x(k[9]) = sxx + syy;
  }
  const Index r0 = 10 * static_cast<Index>(links.size());
  for (std::size_t f = 0; f < nonnegative.size(); ++f) x(nonnegative[f]) = s(r0 + static_cast<Index>(f));
}

void ConsistentCone::project(Eigen::Ref<Vector> v) const {
  for (Index i = 0; i < links; ++i) {
    double* block = v.data() + 10 * i;
    const double eps = margin[static_cast<std::size_t>(i)];
    const SymmetricEigen<Eigen::Matrix4d> eig = symmetric_eigen<Eigen::Matrix4d>(unpack(block));
    if (eig.values.minCoeff() >= eps) continue;  // already inside: keep v exactly
    const Eigen::Vector4d clamped = eig.values.cwiseMax(eps);
    pack(eig.vectors * clamped.asDiagonal() * eig.vectors.transpose(), block);
  }
  for (Index f = 0; f < nonnegative; ++f) v(10 * links + f) = std::max(v(10 * links + f), 0.0);
}

double ConsistentCone::min_eigenvalue(const VectorCRef& v, Index link) const {
  return eigenvalues(v.data() + 10 * link).minCoeff();
}

double ConsistentCone::max_eigenvalue(const VectorCRef& v, Index link) const {
  return eigenvalues(v.data() + 10 * link).maxCoeff();
}

bool ConsistentCone::contains(const VectorCRef& v) const {
  for (Index i = 0; i < links; ++i) {
    if (!(min_eigenvalue(v, i) >= 0.0)) return false;
  }
  for (Index f = 0; f < nonnegative; ++f) {
    if (!(v(10 * links + f) >= 0.0)) return false;
  }
  return true;
}

AdmmResult solve_admm(const AdmmProblem& problem, const Matrix& m, const ConsistentCone& cone, const VectorCRef& x_start,
                      const AdmmSettings& settings) {
  const Matrix& n = problem.basis;
  const Matrix mn = m * n;
  const Vector c = m * problem.x0;
  const Matrix hw = n.transpose() * problem.hessian * n;
  const Vector qw = n.transpose() * (problem.linear - problem.hessian * problem.x0);
  const Matrix mtm = mn.transpose() * mn;

  // ρ starts where the objective's and the constraint's curvatures balance.
  double rho = mtm.trace() > 0.0 && hw.trace() > 0.0 ? hw.trace() / mtm.trace() : 1.0;
  Eigen::LLT<Matrix> llt(hw + rho * mtm);

  AdmmResult result;
  if (llt.info() != Eigen::Success) {
    result.outcome = AdmmOutcome::NumericalIssue;
    return result;
  }
  Vector s = m * x_start;
  cone.project(s);
  Vector u = Vector::Zero(s.size()), s_old = s, w = Vector::Zero(n.cols()), v = m * x_start;
  for (int it = 1; it <= settings.max_iterations; ++it) {
    w = llt.solve(qw + rho * (mn.transpose() * (s - u - c)));
    v.noalias() = mn * w;
    v += c;
    s_old = s;
    s = v + u;
    cone.project(s);
    u += v - s;
    result.iterations = it;
    if (it % kCheckEvery != 0 && it != settings.max_iterations) continue;

    const double r_p = (v - s).norm();
    const double r_d = rho * (mn.transpose() * (s - s_old)).norm();
    const double scale_p = std::max(v.norm(), s.norm());
    const double scale_d = std::max({rho * (mn.transpose() * u).norm(), (hw * w).norm(), qw.norm()});
    const double eps_p = settings.tolerance * scale_p + std::numeric_limits<double>::min();
    const double eps_d = settings.tolerance * scale_d + std::numeric_limits<double>::min();
    if (r_p <= eps_p && r_d <= eps_d) {
      result.x_in_cone = cone.contains(v);
      if (result.x_in_cone || !settings.require_x_in_cone) {
        result.outcome = AdmmOutcome::Converged;
        break;
      }
    }
    // Residual balancing (OSQP's rule): move ρ by sqrt of the ratio of the
    // relative residuals when it is off by more than 5×.
    const double ratio = std::sqrt((r_p / std::max(scale_p, 1e-300)) / std::max(r_d / std::max(scale_d, 1e-300), 1e-300));
    if (ratio > 5.0 || ratio < 0.2) {
      const double factor = std::clamp(ratio, 1e-3, 1e3);
      rho *= factor;
      u /= factor;
      llt.compute(hw + rho * mtm);
      if (llt.info() != Eigen::Success) {
        result.outcome = AdmmOutcome::NumericalIssue;
        return result;
      }
    }
  }
  result.x = problem.x0 + n * w;
  result.s = s;
  if (result.outcome != AdmmOutcome::Converged) result.x_in_cone = cone.contains(v);
  return result;
}

}  // namespace dynkern::detail
