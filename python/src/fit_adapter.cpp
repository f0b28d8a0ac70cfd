#include "fit_adapter.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/selection/cv.hpp"
#include "dynkern/selection/sparse_lowrank_cv.hpp"

namespace dynkern::python {

namespace {

// The checks of cli/common.cpp, naming the Python keyword.
void require_positive(const std::string& name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) throw_invalid(name, "a finite value > 0", format_value(value));
}

void require_non_negative(const std::string& name, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) throw_invalid(name, "a finite value >= 0", format_value(value));
}

void require_finite(const std::string& name, const std::vector<double>& values) {
  for (double v : values) {
    if (!std::isfinite(v)) throw_invalid(name, "finite numbers", format_value(v));
  }
}

// Under cv a single value fixes that parameter (a one-value grid), as in `dynkern fit`.
std::vector<double> grid_from(const std::string& grid_name, const std::vector<double>& grid,
                              const std::string& single_name, const std::optional<double>& single) {
  if (!grid.empty() && single) throw InvalidArgument(single_name + " and " + grid_name + " both given: use one of them");
  require_finite(grid_name, grid);
  if (single) return {*single};
  return grid;
}

KernelParams kernel_params(const FitSettings& s) {
  KernelParams kp;
  kp.type = parse_kernel_type(s.kernel);
  kp.sigma = s.sigma.value_or(1.0);
  kp.sigma_rbfs = s.sigma_rbfs.value_or(1.0);
  kp.delta = s.delta.value_or(0.5);
  require_positive("sigma", kp.sigma);
  require_positive("sigma_rbfs", kp.sigma_rbfs);
  if (!(kp.delta >= 0.0 && kp.delta <= 1.0)) throw_invalid("delta", "a value in [0, 1]", format_value(kp.delta));
  if (s.ignore_q_auto && s.cv == 0) throw InvalidArgument("ignore_q='auto' needs cv=K (cross-validation decides it)");
  kp.ignore_q = s.ignore_q;
  return kp;
}

// The sparse + low-rank options (cmd_fit.cpp's set_sparse_options).
void set_sparse_options(const FitSettings& s, FitOptions& options) {
  SparseLowRankOptions& o = options.sparse;
  o.rank = s.rank;
  o.centres = options.nystrom.centres;
  o.tiles.tile_size = s.tile_size;
  o.taper_smoothness = s.taper_smoothness;
  o.factorization = parse_sparse_factorization(s.sparse_factorization);
  require_non_negative("max_factor_mib", s.max_factor_mib);
  o.max_factor_bytes = s.max_factor_mib * 1024.0 * 1024.0;
  if (s.taper_smoothness < 0 || s.taper_smoothness > 2) {
    throw_invalid("taper_smoothness", "0, 1 or 2", std::to_string(s.taper_smoothness));
  }
  if (s.cv == 0) {
    if (!s.taper_radius_grid.empty()) throw InvalidArgument("taper_radius_grid needs cv=K");
    if (!s.taper_radius) throw InvalidArgument("taper_radius is required with solver='sparse-lowrank' (or cross-validate with cv=K)");
    require_positive("taper_radius", *s.taper_radius);
    o.taper_radius = *s.taper_radius;
  } else if (s.taper_radius) {
    if (!s.taper_radius_grid.empty()) throw InvalidArgument("taper_radius and taper_radius_grid both given: use one of them");
    require_positive("taper_radius", *s.taper_radius);
  }
  o.validate();
}

// Solver, scaling and backend options, in the order `dynkern fit` checks them.
FitOptions fit_options(const FitSettings& s) {
  FitOptions o;
  o.exact.backend = parse_cholesky_backend(s.cholesky.c_str());
  if (s.tile_size < 1) throw_invalid("tile_size", ">= 1", std::to_string(s.tile_size));
  o.exact.tiles.tile_size = s.tile_size;
  // Under cv the inputs are scaled unless scale_inputs=False (the CLI's --raw).
  o.scale_inputs = s.scale_inputs.value_or(s.cv > 0);
  o.standardize_targets = s.standardize_targets;
  o.solver = parse_solver_kind(s.solver);
  if (s.rank < 1) throw_invalid("rank", ">= 1", std::to_string(s.rank));
  o.nystrom.rank = s.rank;
  o.nystrom.centres.method = parse_centre_selection(s.centres);
  o.nystrom.centres.seed = s.seed;
  if (s.pivot_pool < 0) throw_invalid("pivot_pool", ">= 0 (0 = all samples)", std::to_string(s.pivot_pool));
  o.nystrom.centres.pivot_pool = s.pivot_pool;
  o.nystrom.tiles.tile_size = s.tile_size;
  o.nystrom.formulation = parse_nystrom_formulation(s.nystrom_formulation);
  o.features.features = s.rank;
  o.features.seed = s.seed;
  o.features.pol = parse_pol_features(s.pol_features);
  if (o.solver == SolverKind::Nystrom) o.nystrom.validate();
  const bool sparse = o.solver == SolverKind::SparseLowRank;
  if (sparse) set_sparse_options(s, o);
  if (!sparse && (s.taper_radius || !s.taper_radius_grid.empty())) {
    throw InvalidArgument("taper_radius and taper_radius_grid need solver='sparse-lowrank'");
  }
  if (o.solver == SolverKind::RandomFeatures) {
    std::string why;
    if (!o.features.is_valid(&why)) throw_invalid("rank", "an even feature count >= 2 for solver='rff'", std::to_string(s.rank));
  }
  return o;
}

// The cross-validation options (cmd_fit.cpp's --cv block), validated before any data are used.
CvOptions cv_options(const FitSettings& s, const KernelParams& kp, const FitOptions& fit) {
  CvOptions cv;
  cv.kernel = kp.type;
  cv.ignore_q_options = s.ignore_q_auto ? std::vector<std::vector<int>>{{}, {1}} : std::vector<std::vector<int>>{kp.ignore_q};
  cv.folds = s.cv;
  cv.seed = s.seed;
  cv.tiles = fit.exact.tiles;
  cv.lambda_path.backend = fit.exact.backend;
  cv.lambda_path.method = parse_lambda_path_method(s.lambda_path.c_str());
  cv.grid.sigma = grid_from("sigma_grid", s.sigma_grid, "sigma", s.sigma);
  cv.grid.sigma_rbfs = grid_from("sigma_rbfs_grid", s.sigma_rbfs_grid, "sigma_rbfs", s.sigma_rbfs);
  cv.grid.delta = grid_from("delta_grid", s.delta_grid, "delta", s.delta);
  if (!s.lambda_grid.empty() && !s.lam.empty()) throw InvalidArgument("lam and lambda_grid both given: use one of them");
  require_finite("lambda_grid", s.lambda_grid);
  cv.grid.lambda = s.lambda_grid.empty() ? s.lam : s.lambda_grid;
  if (!s.sigma_grid_median.empty()) {
    require_finite("sigma_grid_median", s.sigma_grid_median);
    cv.grid.median_multiples = s.sigma_grid_median;
    const bool mkl = kp.type == KernelType::Mkl;
    if (mkl ? !cv.grid.sigma_rbfs.empty() : !cv.grid.sigma.empty()) {
      throw InvalidArgument(std::string("sigma_grid_median and ") + (mkl ? "sigma_rbfs/sigma_rbfs_grid" : "sigma/sigma_grid") +
                            " both given: use one of them");
    }
  }
  // Validate the given grids now (the empty ones get data-dependent defaults later).
  CvGrid check = cv.grid;
  if (check.sigma.empty()) check.sigma = {1.0};
  if (check.sigma_rbfs.empty()) check.sigma_rbfs = {1.0};
  if (check.delta.empty()) check.delta = {0.5};
  if (check.lambda.empty()) check.lambda = {1.0};
  check.validate(kp.type);
  return cv;
}

void check_settings(const FitSettings& s) {
  if (s.cv < 0 || s.cv == 1) throw_invalid("cv", "a number of folds >= 2 (0 = no cross-validation)", std::to_string(s.cv));
  require_finite("lam", s.lam);
  for (double l : s.lam) require_non_negative("lam", l);
  if (s.lam.empty() && s.cv == 0) throw InvalidArgument("lam is required with cv=0 (or cross-validate with cv=K)");
  if (s.cv == 0 && (!s.sigma_grid.empty() || !s.sigma_rbfs_grid.empty() || !s.delta_grid.empty() ||
                    !s.lambda_grid.empty() || !s.sigma_grid_median.empty())) {
    throw InvalidArgument("the *_grid settings need cv=K");
  }
}

// The robot layout: X n × 3N, Y n × N. General data (SPEC §9) arrive with the refactor.
int check_layout(const StridedView& X, const StridedView& Y) {
  if (X.rows < 1) throw_invalid("X", ">= 1 sample", "0");
  if (Y.rows != X.rows) {
    throw_invalid("Y", std::to_string(X.rows) + " rows (one per row of X)", std::to_string(Y.rows));
  }
  if (Y.cols < 1) throw_invalid("Y", ">= 1 column (one per joint)", "0");
  if (X.cols != 3 * Y.cols) {
    throw_invalid("X", "3N = " + std::to_string(3 * Y.cols) + " columns (q, qd, qdd of the N = " +
                           std::to_string(Y.cols) + " joints of Y; this build fits the robot layout only)",
                  std::to_string(X.cols) + " columns");
  }
  return static_cast<int>(Y.cols);
}

JointChoice choice(const KernelParams& kernel, double lambda, double taper_radius) { return {kernel, lambda, taper_radius}; }

CvRecord record_of(const CvResult& r) {
  CvRecord out;
  for (const CvCandidate& c : r.candidates) out.candidates.push_back({choice(c.kernel, c.lambda, 0.0), c.mse});
  out.best = r.best;
  out.folds = r.folds;
  return out;
}

CvRecord record_of(const SparseLowRankCvResult& r) {
  CvRecord out;
  for (const SparseLowRankCvCandidate& c : r.candidates) {
    out.candidates.push_back({choice(c.kernel, c.lambda, c.taper_radius), c.mse});
  }
  out.best = r.best;
  out.folds = r.folds;
  return out;
}

// fit with cv=K and solver='sparse-lowrank' (cmd_fit.cpp's run_sparse_lowrank_cv).
FitResult fit_sparse_lowrank_cv(const FitSettings& s, const CvOptions& cv, const FitOptions& options, const Dataset& train,
                                const ProgressCallback& progress, FitOutcome& out) {
  SparseLowRankCvOptions o;
  o.kernel = cv.kernel;
  o.ignore_q_options = cv.ignore_q_options;
  o.grid = cv.grid;
  o.folds = cv.folds;
  o.seed = cv.seed;
  require_finite("taper_radius_grid", s.taper_radius_grid);
  o.taper_radii = s.taper_radius_grid;
  if (s.taper_radius) o.taper_radii = {*s.taper_radius};
  for (double r : o.taper_radii) require_positive("taper_radius_grid", r);
  o.progress = progress;
  SparseLowRankCvResult r;
  FitResult result = fit_model_sparse_lowrank_cv(train, o, options, &r);
  if (result.status == Status::Successful) out.cv = record_of(r);
  return result;
}

FitResult run(const FitSettings& s, const KernelParams& kp, const CvOptions& cv, FitOptions& options, const Dataset& train,
              const ProgressCallback& progress, FitOutcome& out) {
  if (s.cv > 0 && options.solver == SolverKind::SparseLowRank) {
    return fit_sparse_lowrank_cv(s, cv, options, train, progress, out);
  }
  if (s.cv > 0) {
    CvOptions o = cv;
    o.progress = progress;
    CvResult r;
    FitResult result = fit_model_cv(train, o, options, &r);
    if (result.status == Status::Successful) out.cv = record_of(r);
    return result;
  }
  if (s.lam.size() != 1 && s.lam.size() != static_cast<std::size_t>(train.dof)) {
    throw_invalid("lam", "1 value or N = " + std::to_string(train.dof) + " values (one per joint)",
                  std::to_string(s.lam.size()) + " values");
  }
  for (double l : s.lam) options.joints.push_back({kp, l});
  return fit_model(train, options);
}

}  // namespace

FitOutcome fit(const FitSettings& s, const StridedView& X, const StridedView& Y, const ProgressCallback& progress) {
  // Every setting is checked before the data are touched, as `dynkern fit` does.
  check_settings(s);
  KernelParams kp = kernel_params(s);
  FitOptions options = fit_options(s);
  const CvOptions cv = s.cv > 0 ? cv_options(s, kp, options) : CvOptions{};
  const int dof = check_layout(X, Y);
  kp.dof = dof;
  (void)Kernel(kp);  // validates the joint selection against N before the work starts
  if (s.cv > 0 && X.rows < s.cv) {
    throw_invalid("cv", "at most n_samples = " + std::to_string(X.rows) + " folds (at least one sample per fold)",
                  std::to_string(s.cv));
  }
  const Dataset train{dof, to_matrix(X), to_matrix(Y)};
  FitOutcome out;
  FitResult result;
  try {
    result = run(s, kp, cv, options, train, progress, out);
  } catch (const IoError&) {
    throw;
  } catch (const std::runtime_error& e) {
    // The CV drivers throw std::runtime_error when every candidate failed for an output.
    throw NumericalFailure(e.what());
  }
  if (result.status != Status::Successful) throw NumericalFailure(result.message);
  out.model = std::move(result.model);
  out.scale_inputs = options.scale_inputs;
  out.standardize_targets = options.standardize_targets;
  out.jitter = result.jitter;
  out.formulation = to_string(result.formulation);
  out.condition_estimate = result.condition_estimate;
  out.rank = result.rank;
  return out;
}

std::vector<JointChoice> joint_choices(const Model& model) {
  std::vector<JointChoice> joints(static_cast<std::size_t>(model.dof));
  auto put = [&](const std::vector<int>& js, const std::vector<double>& lambda, const KernelParams& k, double radius) {
    for (std::size_t c = 0; c < js.size(); ++c) {
      joints[static_cast<std::size_t>(js[c])] = {k, c < lambda.size() ? lambda[c] : 0.0, radius};
    }
  };
  for (const ExpansionPart& p : model.parts) put(p.joints, p.lambda, p.kernel.params(), 0.0);
  for (const FeaturePart& p : model.feature_parts) put(p.joints, p.lambda, p.map.kernel, 0.0);
  for (const SparseLowRankPart& p : model.sparse_parts) put(p.joints, p.lambda, p.kernel.params(), p.taper.radius);
  return joints;
}

}  // namespace dynkern::python
