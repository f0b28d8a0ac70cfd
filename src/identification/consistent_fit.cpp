#include "identification/consistent_fit.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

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

Completion consistent_completion(const ConsistencyGeometry& g, const AffineSet& set, const Vector& closest,
                                 const ConsistencyOptions& options) {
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
                                      const ConsistencyGeometry& g, const ParameterFitOptions& options) {
  const Matrix e = base.combination();
  const Matrix gbb = problem.gram(base.independent, base.independent);
  const double mu = options.ridge * (gbb.trace() > 0.0 ? gbb.trace() / static_cast<double>(base.rank()) : 1.0);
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
  return out;
}

}  // namespace dynkern::detail
