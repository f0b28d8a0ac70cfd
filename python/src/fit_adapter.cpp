#include "fit_adapter.hpp"

#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include "dynkern/core/error.hpp"
#include "dynkern/identification/mean_settings.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/selection/cv.hpp"

// The translation below follows cli/cmd_fit.cpp step by step (the tests hold
// the two to the same model file, byte for byte): kernel_params, fit_options,
// check_combinations (check_flag_combinations), cv_options, and the library's
// validation with its parameter names replaced by the keywords
// (with_keyword_names, as validate_flags does with the flags).

namespace dynkern::python {

namespace {

// `check()` with the library's parameter names in its InvalidArgument replaced
// by the estimator's keywords ("lambda: expected ..." → "lam: expected ...").
void with_keyword_names(const std::function<void()>& check) {
  static const std::pair<const char*, const char*> kNames[] = {
      {"lambda", "lam"},           {"taper radius", "taper_radius"}, {"taper smoothness", "taper_smoothness"},
      {"max_factor_bytes", "max_factor_mib"}, {"features", "rank"},  // rff's feature count D
  };
  static const std::pair<const char*, const char*> kGrids[] = {
      {"median multiples and the sigma grid", "sigma_grid_median and sigma/sigma_grid"},
      {"median multiples and the sigma_rbfs grid", "sigma_grid_median and sigma_rbfs/sigma_rbfs_grid"},
      {"median multiples", "sigma_grid_median"},
      {"sigma_rbfs grid", "sigma_rbfs_grid"}, {"sigma grid", "sigma_grid"}, {"lambda grid", "lambda_grid"},
      {"delta grid", "delta_grid"},           {"taper radius grid", "taper_radius_grid"},
  };
  try {
    check();
  } catch (const InvalidArgument& e) {
    std::string what = e.what();
    for (const auto& [name, keyword] : kGrids) {
      if (const std::size_t at = what.find(name); at != std::string::npos) {
        throw InvalidArgument(what.replace(at, std::strlen(name), keyword));
      }
    }
    for (const auto& [name, keyword] : kNames) {
      const std::string prefix = std::string(name) + ":";
      if (what.compare(0, prefix.size(), prefix) == 0) throw InvalidArgument(keyword + what.substr(std::strlen(name)));
    }
    throw;
  }
}

// kernel='none': the physics mean alone, so no kernel's settings.
bool no_kernel(const FitSettings& s) { return s.kernel == "none"; }

// The mean's settings: mean='rbd' needs a robot, and its options need the mean (check_mean_flags).
void check_mean_settings(const FitSettings& s) {
  if (!s.mean.empty() && s.mean != "rbd") {
    throw_invalid("mean", "None or 'rbd' (the rigid-body dynamics of robot)", "'" + s.mean + "'");
  }
  const bool mean = s.mean == "rbd";
  if (mean && !s.robot) throw_invalid("mean='rbd'", "robot=a dynkern.Robot or a robot file (URDF or JSON)", "robot=None");
  if (!mean && s.robot) throw InvalidArgument("robot needs mean='rbd' (fit uses a robot only for its physics mean)");
  if (!mean && (s.mean_terms || s.mean_consistency || s.mean_prior)) {
    throw InvalidArgument("mean_terms, mean_consistency and mean_prior need mean='rbd'");
  }
  if (!mean && s.mean_fit) throw InvalidArgument("mean_fit needs mean='rbd'");
  if (mean && s.mean_fit && *s.mean_fit != "joint" && *s.mean_fit != "backfit") {
    throw_invalid("mean_fit", "'joint' or 'backfit'", "'" + *s.mean_fit + "'");
  }
  if (!mean && no_kernel(s)) throw InvalidArgument("kernel='none' needs mean='rbd' (a model of the physics alone)");
  if (no_kernel(s) && (!s.lam.empty() || !s.lambda_grid.empty() || !s.sigma_grid.empty() || s.sigma || s.rank ||
                       s.solver != "exact")) {
    throw InvalidArgument("kernel='none' takes no kernel or solver settings (lam, sigma, solver, rank, grids)");
  }
}

IdentifyOptions identify_options(const FitSettings& s) {
  const MeanSettingsText defaults;
  return identify_options(MeanSettingsText{s.mean_terms.value_or(defaults.terms),
                                           s.mean_consistency.value_or(defaults.consistency),
                                           s.mean_prior.value_or(defaults.prior)},
                          MeanSettingsNames{"mean_terms", "mean_consistency", "mean_prior"});
}

// The physics mean of mean='rbd' (the robot checked against the data's N, as require_robot_dof).
MeanOptions mean_options(const FitSettings& s, const Dataset& train) {
  if (train.general() || s.robot->dof() != train.dof) {
    const std::string data = train.general() ? "general data (X not 3N columns for the N of Y)"
                                             : "the N of Y";
    throw_invalid("robot", "a robot with " + std::to_string(train.outputs()) + " joints (" + data + ")",
                  std::to_string(s.robot->dof()) + " joints" +
                      (s.robot_source.empty() ? std::string() : " in '" + s.robot_source + "'"));
  }
  MeanOptions m;
  m.robot = *s.robot;
  m.identify = identify_options(s);
  if (s.mean_fit) m.fitting = parse_mean_fitting(*s.mean_fit);
  if (s.cv > 0) m.identify.folds = s.cv;  // the prior's weight: contiguous CV over as many blocks
  return m;
}

KernelParams kernel_params(const FitSettings& s) {
  KernelParams kp;
  if (no_kernel(s)) return kp;
  kp.type = parse_kernel_type(s.kernel);
  kp.sigma = s.sigma.value_or(1.0);
  kp.sigma_rbfs = s.sigma_rbfs.value_or(1.0);
  kp.delta = s.delta.value_or(0.5);
  kp.ignore_q = s.ignore_q;
  return kp;
}

// The solver, its settings and the preprocessing (FitOptions without the joint specs).
FitOptions fit_options(const FitSettings& s) {
  FitOptions o;
  o.solver = parse_solver_kind(s.solver);
  o.exact.backend = parse_cholesky_backend(s.cholesky.c_str());
  o.exact.tiles.tile_size = s.tile_size;
  CentreOptions centres;
  centres.method = parse_centre_selection(s.centres);
  centres.seed = s.seed;
  centres.pivot_pool = s.pivot_pool;
  const long rank = s.rank.value_or(1000);
  o.nystrom.rank = rank;
  o.nystrom.centres = centres;
  o.nystrom.tiles.tile_size = s.tile_size;
  o.nystrom.formulation = parse_nystrom_formulation(s.nystrom_formulation);
  o.features.features = rank;
  o.features.seed = s.seed;
  o.features.pol = parse_pol_features(s.pol_features);
  o.sparse.rank = rank;
  o.sparse.centres = centres;
  o.sparse.tiles.tile_size = s.tile_size;
  o.sparse.taper_smoothness = s.taper_smoothness;
  o.sparse.factorization = parse_sparse_factorization(s.sparse_factorization);
  o.sparse.max_factor_bytes = s.max_factor_mib * 1024.0 * 1024.0;
  // Under cv the inputs are scaled unless scale_inputs=False (the CLI's --raw); targets stay raw
  // unless standardize_targets (cmd_fit.cpp says why).
  o.scale_inputs = s.scale_inputs.value_or(s.cv > 0);
  o.standardize_targets = s.standardize_targets;
  return o;
}

// Settings that belong to another kernel, solver or mode are refused rather than ignored.
void check_combinations(const FitSettings& s, KernelType type, SolverKind solver) {
  if (s.cv < 0 || s.cv == 1) throw_invalid("cv", "a number of folds >= 2 (0 = no cross-validation)", std::to_string(s.cv));
  if (no_kernel(s)) return;
  const bool mkl = type == KernelType::Mkl;
  if (!mkl && (s.delta || !s.delta_grid.empty())) throw InvalidArgument("delta and delta_grid need kernel='mkl'");
  if (!mkl && (s.sigma_rbfs || !s.sigma_rbfs_grid.empty())) {
    throw InvalidArgument("sigma_rbfs and sigma_rbfs_grid need kernel='mkl' (pol, rbf and rbfs take sigma)");
  }
  if (s.rank && solver == SolverKind::Exact) throw InvalidArgument("rank needs solver='nystrom', 'rff' or 'sparse-lowrank'");
  const bool sparse = solver == SolverKind::SparseLowRank;
  if (!sparse && (s.taper_radius || !s.taper_radius_grid.empty())) {
    throw InvalidArgument("taper_radius and taper_radius_grid need solver='sparse-lowrank'");
  }
  if (sparse && s.cv == 0 && !s.taper_radius) {
    throw InvalidArgument("taper_radius is required with solver='sparse-lowrank' (or cross-validate with cv=K)");
  }
  if (s.cv == 0) {
    if (s.lam.empty()) throw InvalidArgument("lam is required with cv=0 (or cross-validate with cv=K)");
    if (s.ignore_q_auto) throw InvalidArgument("ignore_q='auto' needs cv=K (cross-validation decides it)");
    if (!s.sigma_grid.empty() || !s.sigma_rbfs_grid.empty() || !s.delta_grid.empty() || !s.lambda_grid.empty() ||
        !s.sigma_grid_median.empty() || !s.taper_radius_grid.empty()) {
      throw InvalidArgument("the *_grid settings need cv=K");
    }
  }
}

// Under cv a single value fixes that parameter (a one-value grid).
std::vector<double> grid_from(const std::string& grid_name, const std::vector<double>& grid,
                              const std::string& single_name, const std::optional<double>& single) {
  if (!grid.empty() && single) throw InvalidArgument(single_name + " and " + grid_name + " both given: use one of them");
  if (single) return {*single};
  return grid;
}

CvOptions cv_options(const FitSettings& s, const KernelParams& kp) {
  CvOptions cv;
  cv.kernel = kp.type;
  cv.ignore_q_options = s.ignore_q_auto ? std::vector<std::vector<int>>{{}, {1}} : std::vector<std::vector<int>>{kp.ignore_q};
  cv.folds = s.cv;
  cv.seed = s.seed;
  cv.split = parse_cv_split(s.cv_split);
  cv.lambda_path.backend = parse_cholesky_backend(s.cholesky.c_str());
  cv.lambda_path.method = parse_lambda_path_method(s.lambda_path.c_str());
  cv.grid.sigma = grid_from("sigma_grid", s.sigma_grid, "sigma", s.sigma);
  cv.grid.sigma_rbfs = grid_from("sigma_rbfs_grid", s.sigma_rbfs_grid, "sigma_rbfs", s.sigma_rbfs);
  cv.grid.delta = grid_from("delta_grid", s.delta_grid, "delta", s.delta);
  if (!s.lambda_grid.empty() && !s.lam.empty()) throw InvalidArgument("lam and lambda_grid both given: use one of them");
  cv.grid.lambda = s.lambda_grid.empty() ? s.lam : s.lambda_grid;
  cv.grid.taper_radius = grid_from("taper_radius_grid", s.taper_radius_grid, "taper_radius", s.taper_radius);
  cv.grid.median_multiples = s.sigma_grid_median;
  cv.grid.validate(kp.type);  // the given grids; the empty ones get data-dependent defaults later
  return cv;
}

// The training set: the robot layout (X n × 3N: q, qd, qdd; Y n × N) when
// the shapes allow it, as a CSV with q.., qd.., qdd.., tau.. columns is read;
// otherwise general data (SPEC §9: X n × d, Y n × k), which only rbf fits.
Dataset training_set(const FitSettings& s, KernelType type, const StridedView& X, const StridedView& Y) {
  if (X.rows < 1) throw_invalid("X", ">= 1 sample", "0");
  if (Y.rows != X.rows) {
    throw_invalid("Y", std::to_string(X.rows) + " rows (one per row of X)", std::to_string(Y.rows));
  }
  if (Y.cols < 1) throw_invalid("Y", ">= 1 column (one per output)", "0");
  if (X.cols < 1) throw_invalid("X", ">= 1 column (one per input)", "0");
  if (X.cols == 3 * Y.cols) return Dataset{static_cast<int>(Y.cols), to_matrix(X), to_matrix(Y)};
  const std::string robot = "the robot layout: X of 3N = " + std::to_string(3 * Y.cols) + " columns (q, qd, qdd of the N = " +
                            std::to_string(Y.cols) + " joints of Y; got " + std::to_string(X.cols) +
                            " columns, general data, which only kernel='rbf' fits)";
  if (type != KernelType::Rbf) throw InvalidArgument("kernel='" + s.kernel + "' needs " + robot);
  if (!s.ignore_q.empty() || s.ignore_q_auto) throw InvalidArgument("ignore_q needs " + robot);
  return Dataset{0, to_matrix(X), to_matrix(Y)};
}

CvRecord record_of(const CvResult& r) {
  CvRecord out;
  for (const CvCandidate& c : r.candidates) out.candidates.push_back({{c.kernel, c.lambda, c.taper_radius}, c.mse});
  out.best = r.best;
  out.folds = r.folds;
  out.split = to_string(r.split);
  out.split_reason = r.split_reason;
  return out;
}

// Everything that can be checked before the data are seen, as `dynkern fit` checks it.
void prepare(const FitSettings& s, const KernelParams& kp, FitOptions& options, CvOptions& cv) {
  check_combinations(s, kp.type, options.solver);
  with_keyword_names([&] {
    if (s.mean == "rbd") (void)identify_options(s);
    if (no_kernel(s)) {
      // the mean alone: no joint specs, no CV of kernels
    } else if (s.cv > 0) {
      cv = cv_options(s, kp);
    } else {
      for (double l : s.lam) options.joints.push_back({kp, l, s.taper_radius.value_or(0.0)});
    }
    options.validate();
  });
}

}  // namespace

FitOutcome fit(const FitSettings& s, const StridedView& X, const StridedView& Y, const ProgressCallback& progress) {
  check_mean_settings(s);
  const KernelParams kp = kernel_params(s);
  FitOptions options = fit_options(s);
  CvOptions cv;
  prepare(s, kp, options, cv);
  const Dataset train = training_set(s, kp.type, X, Y);
  const int outputs = train.outputs();
  if (s.robot) options.mean = mean_options(s, train);
  if (!no_kernel(s) && s.cv == 0 && options.joints.size() != 1 && options.joints.size() != static_cast<std::size_t>(outputs)) {
    throw_invalid("lam",
                  "1 value or " + std::string(train.general() ? "k = " : "N = ") + std::to_string(outputs) +
                      " values (one per " + (train.general() ? "output)" : "joint)"),
                  std::to_string(options.joints.size()) + " values");
  }
  if (s.cv > X.rows) {
    throw_invalid("cv", "at most n_samples = " + std::to_string(X.rows) + " folds (at least one sample per fold)",
                  std::to_string(s.cv));
  }
  FitOutcome out;
  FitResult result;
  options.progress = progress;
  try {
    if (!no_kernel(s) && s.cv > 0) {
      cv.progress = progress;
      CvResult r;
      result = fit_model_cv(train, cv, options, &r);
      out.cv = record_of(r);
    } else {
      result = fit_model(train, options);
    }
  } catch (const IoError&) {
    throw;
  } catch (const std::runtime_error& e) {
    // The CV driver throws std::runtime_error when every candidate failed for an output.
    throw NumericalFailure(e.what());
  }
  if (result.status != Status::Successful) throw NumericalFailure(result.message);
  out.model = std::move(result.model);
  out.scale_inputs = options.scale_inputs;
  out.standardize_targets = options.standardize_targets;
  out.parts = std::move(result.parts);
  if (result.mean) {
    out.mean_parameters = result.mean->identification.parameters;
    out.mean_summary = describe_mean(*result.mean);
  }
  return out;
}

std::vector<JointChoice> joint_choices(const Model& model) {
  std::vector<JointChoice> joints(static_cast<std::size_t>(model.dof));
  for (JointChoice& j : joints) j.has_kernel = false;
  for (const ModelPart& part : model.parts) {
    if (std::holds_alternative<RigidBodyPart>(part)) continue;  // the physics mean: no kernel
    const std::vector<int>& js = part_joints(part);
    const std::vector<double>& lambda = part_lambda(part);
    const auto* sparse = std::get_if<SparseLowRankPart>(&part);
    for (std::size_t c = 0; c < js.size(); ++c) {
      joints[static_cast<std::size_t>(js[c])] = {part_kernel(part), c < lambda.size() ? lambda[c] : 0.0,
                                                 sparse != nullptr ? sparse->taper.radius : 0.0, true};
    }
  }
  return joints;
}

}  // namespace dynkern::python
