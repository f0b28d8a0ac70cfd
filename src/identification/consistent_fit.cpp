#include "identification/consistent_fit.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "core/symmetric_eigen.hpp"
#include "identification/barrier.hpp"
#include "identification/packing.hpp"

namespace dynkern::detail {

namespace {

// Link size floor, relative to the largest link: a link whose closest
// completion is (nearly) zero still gets a margin and a starting point.
constexpr double kSizeFloor = 1e-3;
// Weight of the constrained fit's tie-break towards the reference, relative
// to the data's mean curvature.
constexpr double kTieBreak = 1e-10;
// Barrier targets: the constrained optimum's objective to 1e-12 of ½τᵀτ
// (‖Y(π − π*)‖² ≤ 2(f − f*): predictions within about 1.4e-6 of the optimum's,
// relative to ‖τ‖), the refined completion to 1e-10 of its distance to the
// reference. A fit that rounding stops within kStallSlack of the target counts.
constexpr double kConstrainedGap = 1e-12;
constexpr double kRefineGap = 1e-10;
constexpr double kStallSlack = 1e3;
// The boundary step (boundary.hpp): a face point counts as a completion when
// its base parameters are β̂ to kBoundaryExact in the objective's metric
// (predictions within about that of the least-squares ones, relative); held
// pseudo-inertias are moved kBoundaryShift × the link's size inside; ADMM's
// projection clamps eigenvalues at the margin ε_i, so an eigenvalue up to
// kClampedFactor·ε_i marks a held direction.
constexpr double kBoundaryExact = 1e-10;
constexpr double kBoundaryShift = 1e-12;
constexpr double kClampedFactor = 2.0;
// Faces tried after the constrained barrier: a constraint is held when
// taking its slack to 0 changes the objective by at most θ times the
// barrier's final gap ν/t (negative for a binding one), for each θ.
// Eigen-directions of pseudo-inertias qualify only below kHoldSize × the
// link's size: holding J̃·v = 0 also fixes J̃'s cross terms with v, which a
// cheap but large eigenvalue (a direction the data do not see) cannot tell.
constexpr double kHoldThresholds[] = {1.0, 1e2, 1e4};
constexpr double kHoldSize = 1e-4;

// The unit shift of phase I: the packed identity in every link block, 1 in
// every scalar.
Vector unit_shift(Index blocks, Index scalars) {
  Vector e = Vector::Zero(kPacked * blocks + scalars);
  for (Index i = 0; i < blocks; ++i) e.segment(kPacked * i, 4).setOnes();
  e.tail(scalars).setOnes();
  return e;
}

// The smallest eigenvalue over all blocks and scalars of an image vector.
double smallest(const ConsistentCone& cone, const Vector& s) {
  double low = std::numeric_limits<double>::infinity();
  for (Index i = 0; i < cone.links; ++i) low = std::min(low, cone.min_eigenvalue(s, i));
  for (Index k = 0; k < cone.nonnegative; ++k) low = std::min(low, s(kPacked * cone.links + k));
  return low;
}

double largest_size(const ConsistencyGeometry& g) {
  double big = 1.0;
  if (!g.link_size.empty()) big = *std::max_element(g.link_size.begin(), g.link_size.end());
  return big;
}

ConsistentCone make_cone(const ConsistencyGeometry& g, double margin) {
  ConsistentCone cone;
  cone.links = static_cast<Index>(g.map.links.size());
  cone.nonnegative = static_cast<Index>(g.map.nonnegative.size());
  for (double size : g.link_size) cone.margin.push_back(margin * size);
  return cone;
}

Vector null_coordinates(const AffineSet& set, const Vector& x) {
  if (set.basis.cols() == 0) return Vector();
  return (set.basis.transpose() * set.basis).ldlt().solve(set.basis.transpose() * (x - set.x0));
}

// Phase I on the affine set: min σ s.t. M(π₀ + N·w) + σ·e ∈ 𝒦, from the
// closest point shifted inside; a strictly consistent point as soon as σ
// drops below −(margin·largest link), or proof that none exists.
BarrierResult phase_one(const ConsistencyGeometry& g, const ConsistentCone& cone, const AffineSet& set,
                        const Vector& closest, double margin) {
  const Index d = set.basis.cols();
  BarrierProblem p;
  p.blocks = cone.links;
  p.scalars = cone.nonnegative;
  p.a.resize(g.m.rows(), d + 1);
  p.a.leftCols(d) = g.m * set.basis;
  p.a.col(d) = unit_shift(p.blocks, p.scalars);
  p.c = g.m * set.x0;
  p.hessian = Matrix::Zero(d + 1, d + 1);
  p.centre = Vector::Zero(d + 1);
  p.linear = Vector::Zero(d + 1);
  p.linear(d) = 1.0;  // minimise σ
  Vector z(d + 1);
  z.head(d) = null_coordinates(set, closest);
  const double big = largest_size(g);
  z(d) = std::max(0.0, -smallest(cone, g.m * closest)) + 1e-2 * big;
  BarrierSettings settings;
  settings.phase_one = true;
  settings.stop_below = margin * big;
  settings.gap = 1e-14 * big;
  return solve_barrier(p, z, settings);
}

// From a strictly consistent point w of the affine set, the barrier method
// towards the completion closest to the reference; every iterate is
// strictly consistent and in the affine set.
BarrierResult refine(const ConsistencyGeometry& g, const ConsistentCone& cone, const AffineSet& set, const Vector& w,
                     const Vector& closest) {
  BarrierProblem p;
  p.blocks = cone.links;
  p.scalars = cone.nonnegative;
  p.a = g.m * set.basis;
  p.c = g.m * set.x0;
  // ½(x − π_ref)ᵀH₂(x − π_ref) about its minimiser on the affine set, the closest point.
  p.hessian = set.basis.transpose() * g.metric * set.basis;
  p.centre = null_coordinates(set, closest);
  p.linear = Vector::Zero(w.size());
  const Vector d = w - p.centre;
  BarrierSettings settings;
  settings.gap = kRefineGap * std::max(0.5 * d.dot(p.hessian * d), 1e-300);
  return solve_barrier(p, w, settings);
}

// How much the barrier problem's objective changes when constraint slack
// `slack` along image direction `direction` (one link's block or one entry)
// is taken to 0 from z: g·Δπ + ½ΔπᵀQΔπ, Δπ = −slack·M⁻¹·direction.
double hold_cost(const ConsistencyGeometry& g, const BarrierProblem& p, const Vector& gradient, const Vector& direction,
                 double slack) {
  Vector dpi = Vector::Zero(g.map.parameters);
  g.map.assign_from_image(-slack * direction, dpi);
  return gradient.dot(dpi) + 0.5 * dpi.dot(p.hessian * dpi);
}

// The face of the barrier's point z whose constraints cost at most `limit`
// to hold.
ConeFace cheap_face(const ConsistencyGeometry& g, const BarrierProblem& p, const Vector& z, double limit) {
  const Vector s = g.m * z;
  const Vector gradient = p.hessian * (z - p.centre) + p.linear;
  ConeFace face;
  for (Index i = 0; i < p.blocks; ++i) {
    const SymmetricEigen<Eigen::Matrix4d> eig = symmetric_eigen<Eigen::Matrix4d>(unpack(s.data() + kPacked * i));
    int k = 0;
    for (; k < 4; ++k) {
      Vector direction = Vector::Zero(s.size());
      pack(eig.vectors.col(k) * eig.vectors.col(k).transpose(), direction.data() + kPacked * i);
      const double lambda = eig.values(k);
      if (lambda > kHoldSize * g.link_size[static_cast<std::size_t>(i)]) break;
      if (hold_cost(g, p, gradient, direction, lambda) > limit) break;
    }
    if (k == 0) continue;
    face.links.push_back(i);
    face.eigenvectors.push_back(eig.vectors);
    face.nullity.push_back(k);
  }
  for (Index k = 0; k < p.scalars; ++k) {
    Vector direction = Vector::Zero(s.size());
    direction(kPacked * p.blocks + k) = 1.0;
    if (hold_cost(g, p, gradient, direction, s(kPacked * p.blocks + k)) <= limit) face.zero_entries.push_back(k);
  }
  return face;
}

// The barrier stops ν/t short of the constrained optimum, its binding
// constraints at slacks of order 1/t: the faces its cheapest constraints
// span are solved exactly and the consistent face point with the least
// objective replaces the barrier's point if it is no worse.
void polish_onto_face(const ConsistencyGeometry& g, const BarrierProblem& p, const BaseObjective& objective, double gap,
                      Constrained& out) {
  const auto excess = [&](const Vector& pi) {
    const Vector d = objective.combination * pi - objective.beta;
    return d.dot(objective.curvature * d);
  };
  const Vector barrier_point = out.parameters;
  double best = excess(barrier_point);
  for (double theta : kHoldThresholds) {
    const ConeFace face = cheap_face(g, p, barrier_point, theta * gap);
    if (face.equations() == 0) continue;
    const FacePoint b = fit_on_face(g, objective, face, barrier_point, kBoundaryShift);
    if (!b.consistent) continue;
    const double e = excess(b.parameters);
    if (e <= best) {
      best = e;
      out.parameters = b.parameters;
      out.active = b.equations;
    }
  }
}

}  // namespace

ConsistencyGeometry make_geometry(const ParameterLayout& layout, const ParameterFitOptions& options) {
  ConsistencyGeometry g;
  g.map.parameters = layout.parameters;
  g.map.links = layout.links;
  g.map.nonnegative = layout.nonnegative;
  g.map.length_scale = options.admm.length_scale;
  g.m = g.map.matrix();
  g.metric = g.m.transpose() * g.m;
  std::vector<bool> seen(static_cast<std::size_t>(layout.parameters), false);
  for (const auto& link : layout.links) {
    for (Index k : link) seen[static_cast<std::size_t>(k)] = true;
  }
  for (Index k : layout.nonnegative) seen[static_cast<std::size_t>(k)] = true;
  for (Index k = 0; k < layout.parameters; ++k) {
    if (!seen[static_cast<std::size_t>(k)]) g.metric(k, k) += 1.0;
  }
  g.reference = options.nominal.size() > 0 ? options.nominal : Vector::Zero(layout.parameters);
  return g;
}

AffineSet affine_set(const BaseParameters& base, const Vector& beta) {
  AffineSet set;
  set.x0 = Vector::Zero(base.parameters);
  set.x0(base.independent) = beta;
  set.basis = base.null_space();
  return set;
}

Vector closest_point(ConsistencyGeometry& g, const AffineSet& set) {
  Vector x = set.x0;
  if (set.basis.cols() > 0) {
    const Matrix hw = set.basis.transpose() * g.metric * set.basis;
    x += set.basis * hw.ldlt().solve(set.basis.transpose() * (g.metric * (g.reference - set.x0)));
  }
  ConsistentCone cone;
  cone.links = static_cast<Index>(g.map.links.size());
  cone.nonnegative = static_cast<Index>(g.map.nonnegative.size());
  cone.margin.assign(g.map.links.size(), 0.0);
  Vector s = g.m * x;
  cone.project(s);
  g.link_size.assign(g.map.links.size(), 0.0);
  double big = 0.0;
  for (Index i = 0; i < cone.links; ++i) {
    g.link_size[static_cast<std::size_t>(i)] = cone.max_eigenvalue(s, i);
    big = std::max(big, g.link_size[static_cast<std::size_t>(i)]);
  }
  if (!(big > 0.0)) big = 1.0;
  for (double& size : g.link_size) size = std::max(size, kSizeFloor * big);
  return x;
}

BaseObjective base_objective(const LeastSquaresProblem& problem, const BaseParameters& base, const Vector& beta,
                             double ridge) {
  BaseObjective o;
  o.combination = base.combination();
  o.curvature = problem.gram(base.independent, base.independent);
  const double trace = o.curvature.trace();
  o.ridge = ridge * (trace > 0.0 ? trace / static_cast<double>(base.rank()) : 1.0);
  o.curvature.diagonal().array() += o.ridge;
  o.beta = beta;
  return o;
}

Completion consistent_completion(const ConsistencyGeometry& g, const AffineSet& set, const Vector& closest,
                                 const ConsistencyOptions& options, const BaseObjective& objective) {
  Completion out;
  const ConsistentCone cone = make_cone(g, options.margin);
  AdmmProblem admm;
  admm.hessian = g.metric;
  admm.linear = g.metric * g.reference;
  admm.x0 = set.x0;
  admm.basis = set.basis;
  AdmmSettings settings;
  settings.max_iterations = options.max_iterations;
  settings.tolerance = options.tolerance;
  settings.require_x_in_cone = true;
  const AdmmResult r = solve_admm(admm, g.m, cone, closest, settings);
  out.admm_iterations = r.iterations;
  if (r.outcome == AdmmOutcome::NumericalIssue) {
    out.status = Status::NumericalIssue;
    return out;
  }
  if (r.x_in_cone) {
    out.found = true;
    out.parameters = r.x;
    return out;
  }
  // Not strictly inside: the completion may lie on a face of the cone (the
  // data fix a friction coefficient at 0 or a pseudo-inertia singular, and
  // least squares returns them to rounding) — the face ADMM's projection
  // clamps at, solved exactly.
  // Two faces are tried: the friction entries ADMM's projection clamps at 0,
  // the tie-break towards ADMM's own iterate (which keeps the links where
  // ADMM put them, inside; a link the data fix singular comes out at
  // rounding and joins the face); then every direction the projection
  // clamps, links at their margin included, towards the reference.
  std::vector<double> level(cone.margin.size(), -1.0);
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (attempt == 1) {
      for (std::size_t i = 0; i < level.size(); ++i) level[i] = kClampedFactor * cone.margin[i];
    }
    const ConeFace face = face_of(cone, r.s, level);
    const FacePoint b = fit_on_face(g, objective, face, attempt == 0 ? r.x : g.reference, kBoundaryShift);
    if (b.consistent && b.excess <= kBoundaryExact) {
      out.found = true;
      out.on_boundary = true;
      out.active = b.equations;
      out.parameters = b.parameters;
      return out;
    }
  }
  // ADMM did not reach a consistent point: phase I decides whether one exists.
  const BarrierResult one = phase_one(g, cone, set, closest, options.margin);
  out.newton_steps = one.newton_steps;
  if (one.outcome == BarrierOutcome::NumericalIssue) {
    out.status = Status::NumericalIssue;
    return out;
  }
  if (one.outcome != BarrierOutcome::FoundFeasible) return out;
  const Index d = set.basis.cols();
  const BarrierResult fine = refine(g, cone, set, one.z.head(d), closest);
  out.newton_steps += fine.newton_steps;
  out.found = true;
  out.parameters = set.x0 + set.basis * (fine.outcome == BarrierOutcome::NumericalIssue ? Vector(one.z.head(d)) : fine.z);
  return out;
}

Constrained constrained_least_squares(const LeastSquaresProblem& problem, const BaseParameters& base,
                                      const ConsistencyGeometry& g, const ParameterFitOptions& options,
                                      const BaseObjective& objective) {
  const Matrix& e = objective.combination;
  const double mu = objective.ridge;
  const double eta = kTieBreak * (problem.gram.trace() > 0.0 ? problem.gram.trace() / g.metric.trace() : 1.0);
  BarrierProblem p;
  p.blocks = static_cast<Index>(g.map.links.size());
  p.scalars = static_cast<Index>(g.map.nonnegative.size());
  p.a = g.m;
  p.c = Vector::Zero(g.m.rows());
  p.hessian = problem.gram + mu * e.transpose() * e + eta * g.metric;
  Vector rhs = problem.rhs + eta * (g.metric * g.reference);
  if (mu > 0.0 && options.nominal.size() > 0) rhs += mu * e.transpose() * base.base_values(options.nominal);
  // The objective about the unconstrained optimum: ½(π − π_u)ᵀH(π − π_u) is the
  // increase of ½‖Yπ − τ‖² (plus ridge) over its least value.
  p.centre = p.hessian.ldlt().solve(rhs);
  p.linear = Vector::Zero(rhs.size());

  // Start: every scaled pseudo-inertia a multiple of the identity, the
  // non-negative entries positive, the rest at the unconstrained optimum.
  Vector x = p.centre;
  Vector s = unit_shift(p.blocks, p.scalars);
  for (Index i = 0; i < p.blocks; ++i) s.segment(kPacked * i, 4) *= g.link_size[static_cast<std::size_t>(i)];
  for (Index k = 0; k < p.scalars; ++k) {
    const double v = x(g.map.nonnegative[static_cast<std::size_t>(k)]);
    s(kPacked * p.blocks + k) = std::max(v, 0.0) + 1e-3 * (1.0 + std::abs(v));
  }
  g.map.assign_from_image(s, x);

  BarrierSettings settings;
  settings.gap = kConstrainedGap * std::max(0.5 * problem.target_squares, 1e-300);
  const BarrierResult r = solve_barrier(p, x, settings);
  Constrained out;
  out.parameters = r.z;
  out.newton_steps = r.newton_steps;
  if (r.outcome == BarrierOutcome::NumericalIssue) out.status = Status::NumericalIssue;
  // Stopped by rounding close to the target (predictions within ~sqrt(gap)).
  const bool close = r.outcome == BarrierOutcome::Stalled && r.gap <= kStallSlack * settings.gap;
  if (r.outcome == BarrierOutcome::MaxSteps || (r.outcome == BarrierOutcome::Stalled && !close)) {
    out.status = Status::NotConverging;
  }
  if (r.outcome != BarrierOutcome::NumericalIssue) polish_onto_face(g, p, objective, r.gap, out);
  return out;
}

}  // namespace dynkern::detail
