#include "dynkern/model/fit.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace dynkern {

namespace {
bool same_kernel(const KernelParams& a, const KernelParams& b) {
  return a.type == b.type && a.dof == b.dof && a.sigma == b.sigma && a.sigma_rbfs == b.sigma_rbfs &&
         a.delta == b.delta && a.trace_scale == b.trace_scale && a.ignore_q == b.ignore_q;
}
}  // namespace

const char* to_string(SolverKind solver) {
  switch (solver) {
    case SolverKind::Exact: return "exact";
    case SolverKind::Nystrom: return "nystrom";
    case SolverKind::RandomFeatures: return "rff";
    case SolverKind::SparseLowRank: return "sparse-lowrank";
  }
  return "unknown";
}

SolverKind parse_solver_kind(std::string_view name) {
  for (auto k : {SolverKind::Exact, SolverKind::Nystrom, SolverKind::RandomFeatures, SolverKind::SparseLowRank}) {
    if (name == to_string(k)) return k;
  }
  throw_invalid("solver", "one of exact, nystrom, rff, sparse-lowrank", "'" + std::string(name) + "'");
}

FitResult fit_model(const Dataset& train, const FitOptions& options) {
  const int N = train.dof;
  if (N < 1 || train.X.cols() != 3 * N) {
    throw_invalid("training inputs", "3N columns with N >= 1", std::to_string(train.X.cols()) + " columns");
  }
  if (!train.has_tau()) throw_invalid("training data", "torque columns tau1..tauN", "none");
  if (train.size() < 1) throw_invalid("training data", ">= 1 sample", "0");
  if (options.joints.size() != 1 && options.joints.size() != static_cast<std::size_t>(N)) {
    throw_invalid("joint specs", "1 or " + std::to_string(N), std::to_string(options.joints.size()));
  }
  std::vector<JointSpec> specs(static_cast<std::size_t>(N), options.joints.front());
  if (options.joints.size() == static_cast<std::size_t>(N)) specs = options.joints;
  for (JointSpec& s : specs) {
    if (s.kernel.dof == 0) s.kernel.dof = N;
    if (s.kernel.dof != N) throw_invalid("kernel dof", std::to_string(N) + " (from the data)", std::to_string(s.kernel.dof));
    expand_lambda({s.lambda}, 1);
    if (s.taper_radius == 0.0) s.taper_radius = options.sparse.taper_radius;
    if (options.solver == SolverKind::SparseLowRank && (!(s.taper_radius > 0.0) || !std::isfinite(s.taper_radius))) {
      throw_invalid("taper radius", "a finite value > 0", format_value(s.taper_radius));
    }
  }

  FitResult result;
  Model& model = result.model;
  model.dof = N;
  model.solver = to_string(options.solver);
  if (options.solver == SolverKind::Nystrom) options.nystrom.validate();
  if (options.solver == SolverKind::RandomFeatures) options.features.validate();
  if (options.solver == SolverKind::SparseLowRank) options.sparse.validate();
  const bool sparse = options.solver == SolverKind::SparseLowRank;
  if (options.scale_inputs) {
    // One scaling per model: all joints' kernels see the same inputs, so the
    // scaling follows the first joint's kernel type (rbf also scales q).
    model.input = InputScaling::fit(train.X, specs.front().kernel.type);
    for (const JointSpec& s : specs) {
      if ((s.kernel.type == KernelType::Rbf) != (specs.front().kernel.type == KernelType::Rbf)) {
        throw_invalid("scale_inputs with per-joint kernels", "all joints rbf or none", "a mix");
      }
    }
  }
  if (options.standardize_targets) model.target = TargetScaling::fit(train.tau);
  const Matrix X = model.input.apply(train.X);
  const Matrix Y = model.target.standardise(train.tau);

  std::vector<bool> grouped(static_cast<std::size_t>(N), false);
  for (int j = 0; j < N; ++j) {
    if (grouped[static_cast<std::size_t>(j)]) continue;
    ExpansionPart part{Kernel(specs[static_cast<std::size_t>(j)].kernel), {}, {}, {}, {}, {}};
    for (int c = j; c < N; ++c) {
      if (!grouped[static_cast<std::size_t>(c)] &&
          same_kernel(specs[static_cast<std::size_t>(c)].kernel, specs[static_cast<std::size_t>(j)].kernel) &&
          (!sparse || specs[static_cast<std::size_t>(c)].taper_radius == specs[static_cast<std::size_t>(j)].taper_radius)) {
        part.joints.push_back(c);
        part.lambda.push_back(specs[static_cast<std::size_t>(c)].lambda);
        grouped[static_cast<std::size_t>(c)] = true;
      }
    }
    const PointSet points = part.kernel.prepare(X);
    part.kernel = part.kernel.fitted_to(points);
    Matrix targets(X.rows(), static_cast<Index>(part.joints.size()));
    for (std::size_t c = 0; c < part.joints.size(); ++c) targets.col(static_cast<Index>(c)) = Y.col(part.joints[c]);
    if (options.solver == SolverKind::Exact) {
      ExactFit fit = fit_exact(part.kernel, points, targets, part.lambda, options.exact);
      if (fit.status != Status::Successful) {
        result.status = fit.status;
        result.message = fit.message;
        return result;
      }
      part.centres = X;
      part.alpha = std::move(fit.alpha);
    } else if (options.solver == SolverKind::Nystrom) {
      NystromFit fit = fit_nystrom(part.kernel, points, targets, part.lambda, options.nystrom);
      if (fit.status != Status::Successful) {
        result.status = fit.status;
        result.message = fit.message;
        return result;
      }
      part.centres = X(fit.centres, Eigen::all);
      part.alpha = std::move(fit.alpha);
      result.jitter = std::max(result.jitter, fit.jitter);
      const bool first = model.parts.empty();
      result.condition_estimate = std::max(result.condition_estimate, fit.condition_estimate);
      if (first || fit.formulation == NystromFormulation::Whitened) result.formulation = fit.formulation;
      if (first) result.rank = fit.rank();
    } else if (sparse) {
      SparseLowRankOptions so = options.sparse;
      so.taper_radius = specs[static_cast<std::size_t>(j)].taper_radius;
      SparseLowRankFit fit = fit_sparse_lowrank(part.kernel, points, targets, part.lambda, so);
      result.sparse_stats.push_back(fit.stats);
      if (fit.status != Status::Successful) {
        result.status = fit.status;
        result.message = fit.message;
        return result;
      }
      result.jitter = std::max(result.jitter, fit.jitter);
      if (model.parts.empty() && model.sparse_parts.empty()) result.rank = fit.rank();
      SparseLowRankPart sp{part.kernel, part.joints, part.lambda, fit.taper, X(fit.centres, Eigen::all),
                           std::move(fit.centre_weights), X, std::move(fit.alpha), std::move(fit.residual_basis),
                           {}, {}, {}};
      model.sparse_parts.push_back(std::move(sp));
      continue;
    } else {
      RandomFeatureFit fit = fit_random_features(part.kernel, X, targets, part.lambda, options.features);
      if (fit.status != Status::Successful) {
        result.status = fit.status;
        result.message = fit.message;
        return result;
      }
      if (model.feature_parts.empty()) result.rank = fit.map.dimension();
      model.feature_parts.push_back({std::move(fit.map), part.joints, part.lambda, std::move(fit.weights)});
      continue;
    }
    model.parts.push_back(std::move(part));
  }
  model.finalize();
  result.status = Status::Successful;
  return result;
}

}  // namespace dynkern
