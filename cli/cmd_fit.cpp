// dynkern fit: kernel ridge regression on a data-set CSV, written to a model file.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/selection/cv.hpp"
#include "dynkern/selection/sparse_lowrank_cv.hpp"
#include "progress.hpp"

namespace dynkern::cli {

namespace {

struct FitArgs {
  std::string data;
  std::string kernel;
  double sigma = 1.0;
  double sigma_rbfs = 1.0;
  double delta = 0.5;
  std::string lambda;
  std::string model;
  std::string ignore_q;
  bool scale_inputs = false;
  bool standardize_targets = false;
  bool raw = false;
  int threads = 0;
  long tile_size = 128;
  std::string cholesky = "tiled";
  std::string solver = "exact";
  long rank = 1000;
  std::string centres = "uniform";
  long pivot_pool = 20000;
  std::string pol_features = "auto";
  std::string formulation = "auto";
  // sparse + low-rank
  double taper_radius = 0.0;
  std::string taper_radius_grid;
  int taper_smoothness = 1;
  std::string sparse_factorization = "auto";
  double max_factor_mib = 8192.0;
  // cross-validation
  int cv = 0;
  std::string sigma_grid, sigma_rbfs_grid, delta_grid, lambda_grid, median_multiples;
  std::uint64_t seed = 0;
  std::string lambda_path = "pcg";
  // which of the single-value options were given explicitly
  bool has_sigma = false, has_sigma_rbfs = false, has_delta = false;
};

// Under --cv a single-value option fixes that parameter (a one-value grid).
std::vector<double> grid_from(const std::string& grid_option, const std::string& grid_text, bool has_single,
                              const std::string& single_option, double single) {
  if (!grid_text.empty() && has_single) {
    throw InvalidArgument(single_option + " and " + grid_option + " both given: use one of them");
  }
  if (!grid_text.empty()) return parse_number_list(grid_option, grid_text);
  if (has_single) return {single};
  return {};
}

std::string joint_list(const std::vector<int>& v) {
  if (v.empty()) return "-";
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s;
}

void print_cv_choice(const CvResult& r, const Dataset& train, KernelType type, bool show_ignore, SolverKind solver) {
  const int folds = 1 + *std::max_element(r.folds.begin(), r.folds.end());
  if (solver == SolverKind::Exact) {
    std::printf("cross-validation: %zu candidates, %d folds; lambda path: %d factorizations, %d CG solves (%d iterations, %d fallbacks)\n",
                r.candidates.size(), folds, r.path.factorizations, r.path.cg_solves, r.path.cg_iterations,
                r.path.cg_fallbacks);
  } else {
    std::printf("cross-validation: %zu candidates, %d folds, %s solver (all folds and lambdas from one pass per candidate)\n",
                r.candidates.size(), folds, to_string(solver));
  }
  const bool mkl = type == KernelType::Mkl;
  std::printf("%-6s %12s %s %12s %16s%s\n", "joint", "sigma", mkl ? "  sigma_rbfs        delta" : "", "lambda",
              "validation_mse", show_ignore ? "  ignore_q" : "");
  for (int j = 0; j < train.dof; ++j) {
    const CvCandidate& c = r.candidates[static_cast<std::size_t>(r.best[static_cast<std::size_t>(j)])];
    if (mkl) {
      std::printf("%-6s %12.5g %12.5g %12.5g %12.5g %16.6e", ("tau" + std::to_string(j + 1)).c_str(), c.kernel.sigma,
                  c.kernel.sigma_rbfs, c.kernel.delta, c.lambda, c.mse[j]);
    } else {
      std::printf("%-6s %12.5g  %12.5g %16.6e", ("tau" + std::to_string(j + 1)).c_str(), c.kernel.sigma, c.lambda,
                  c.mse[j]);
    }
    std::printf("%s\n", show_ignore ? ("  " + joint_list(c.kernel.ignore_q)).c_str() : "");
  }
}

// The sparse + low-rank options of the command line (every check before any data is read).
void set_sparse_options(const FitArgs& a, FitOptions& options) {
  SparseLowRankOptions& o = options.sparse;
  o.rank = a.rank;
  o.centres = options.nystrom.centres;
  o.tiles.tile_size = a.tile_size;
  o.taper_smoothness = a.taper_smoothness;
  o.factorization = parse_sparse_factorization(a.sparse_factorization);
  require_non_negative("--max-factor-mib", a.max_factor_mib);
  o.max_factor_bytes = a.max_factor_mib * 1024.0 * 1024.0;
  if (a.taper_smoothness < 0 || a.taper_smoothness > 2) {
    throw_invalid("--taper-smoothness", "0, 1 or 2", std::to_string(a.taper_smoothness));
  }
  if (a.cv == 0) {
    if (!a.taper_radius_grid.empty()) throw InvalidArgument("--taper-radius-grid needs --cv K");
    if (a.taper_radius == 0.0) throw InvalidArgument("--taper-radius is required with --solver sparse-lowrank (or cross-validate with --cv K)");
    require_positive("--taper-radius", a.taper_radius);
    o.taper_radius = a.taper_radius;
  } else if (a.taper_radius != 0.0) {
    if (!a.taper_radius_grid.empty()) throw InvalidArgument("--taper-radius and --taper-radius-grid both given: use one of them");
    require_positive("--taper-radius", a.taper_radius);
  }
  o.validate();
}

// One line per fitted sparse + low-rank part: sizes, memory and time per phase.
void print_sparse_stats(const FitResult& r) {
  for (std::size_t p = 0; p < r.sparse_stats.size(); ++p) {
    const SparseLowRankStats& s = r.sparse_stats[p];
    const double mib = 1.0 / (1024.0 * 1024.0);
    std::printf("sparse part %zu: n = %ld, m = %ld, nnz(S) = %ld (%.1f neighbours per sample, %s search), nnz(L) = %.0f "
                "(fill %.2f, %s, %s ordering), %d factorization%s\n",
                p + 1, static_cast<long>(s.samples), static_cast<long>(s.rank), static_cast<long>(s.nnz), s.neighbours,
                s.neighbour_search.c_str(), s.factor_nnz, s.fill, s.supernodal ? "supernodal" : "simplicial",
                s.ordering.c_str(), s.factorizations, s.factorizations == 1 ? "" : "s");
    std::printf("  memory: U %.1f MiB, S %.1f MiB, CHOLMOD peak %.1f MiB\n", s.basis_bytes * mib, s.sparse_bytes * mib,
                s.factor_bytes * mib);
    std::printf("  time: centres %.3f s, basis %.3f s, neighbours %.3f s, assembly %.3f s, analysis %.3f s, "
                "factorization %.3f s, solves %.3f s, total %.3f s\n",
                s.centre_seconds, s.basis_seconds, s.neighbour_seconds, s.assembly_seconds, s.analysis_seconds,
                s.factor_seconds, s.solve_seconds, s.total_seconds);
  }
}

// fit --solver sparse-lowrank --cv K: the library's sparse + low-rank CV over
// the sigma, lambda and taper-radius grids, then the refit per joint.
FitResult run_sparse_lowrank_cv(const FitArgs& a, const CvOptions& cv, const FitOptions& options, const Dataset& train,
                                bool auto_ignore) {
  SparseLowRankCvOptions o;
  o.kernel = cv.kernel;
  o.ignore_q_options = cv.ignore_q_options;
  o.grid = cv.grid;
  o.folds = cv.folds;
  o.seed = cv.seed;
  if (!a.taper_radius_grid.empty()) o.taper_radii = parse_number_list("--taper-radius-grid", a.taper_radius_grid);
  if (a.taper_radius != 0.0) o.taper_radii = {a.taper_radius};
  for (double r : o.taper_radii) require_positive("--taper-radius-grid", r);
  Progress progress("cv");
  o.progress = [&](int done, int all) { progress.update(done, all); };
  SparseLowRankCvResult r;
  FitResult result = fit_model_sparse_lowrank_cv(train, o, options, &r);
  progress.finish();
  if (result.status != Status::Successful) return result;
  std::printf("cross-validation: %zu candidates, %d folds; %d symbolic analyses, %d numeric factorizations, %d failed systems\n",
              r.candidates.size(), o.folds, r.analyses, r.factorizations, r.failures);
  const bool mkl = cv.kernel == KernelType::Mkl;
  std::printf("%-6s %12s %s %12s %12s %16s%s\n", "joint", "sigma", mkl ? "  sigma_rbfs        delta" : "", "lambda",
              "taper_radius", "validation_mse", auto_ignore ? "  ignore_q" : "");
  for (int j = 0; j < train.dof; ++j) {
    const SparseLowRankCvCandidate& c = r.candidates[static_cast<std::size_t>(r.best[static_cast<std::size_t>(j)])];
    std::printf("%-6s %12.5g ", ("tau" + std::to_string(j + 1)).c_str(), c.kernel.sigma);
    if (mkl) std::printf("%12.5g %12.5g ", c.kernel.sigma_rbfs, c.kernel.delta);
    std::printf("%12.5g %12.5g %16.6e%s\n", c.lambda, c.taper_radius, c.mse[j],
                auto_ignore ? ("  " + joint_list(c.kernel.ignore_q)).c_str() : "");
  }
  return result;
}

void run_fit(const FitArgs& a) {
  // Check every parameter before reading any data.
  KernelParams kp;
  kp.type = parse_kernel_type(a.kernel);
  require_positive("--sigma", a.sigma);
  require_positive("--sigma-rbfs", a.sigma_rbfs);
  require_in_range("--delta", a.delta, 0.0, 1.0);
  kp.sigma = a.sigma;
  kp.sigma_rbfs = a.sigma_rbfs;
  kp.delta = a.delta;
  if (a.cv < 0 || a.cv == 1) throw_invalid("--cv", "a number of folds >= 2 (0 = no cross-validation)", std::to_string(a.cv));
  std::vector<double> lambdas;
  if (!a.lambda.empty()) {
    lambdas = parse_number_list("--lambda", a.lambda);
    for (double l : lambdas) require_non_negative("--lambda", l);
  } else if (a.cv == 0) {
    throw InvalidArgument("--lambda is required (or cross-validate with --cv K)");
  }
  const bool auto_ignore = a.ignore_q == "auto";
  if (auto_ignore && a.cv == 0) throw InvalidArgument("--ignore-q auto needs --cv K (cross-validation decides it)");
  if (!a.ignore_q.empty() && !auto_ignore) kp.ignore_q = parse_int_list("--ignore-q", a.ignore_q);
  if (a.tile_size < 1) throw_invalid("--tile-size", ">= 1", std::to_string(a.tile_size));
  FitOptions options;
  options.exact.backend = parse_cholesky_backend(a.cholesky.c_str());
  options.exact.tiles.tile_size = a.tile_size;
  if (a.raw && a.cv == 0) throw InvalidArgument("--raw needs --cv K (without --cv, fit is raw unless a scaling flag is given)");
  // Under --cv the inputs are scaled unless --raw (it helps every kernel on real robot data, and
  // keeps pol's function space: docs/real-data.md). Target standardisation stays opt-in: it made
  // no measurable difference there, and its centring puts a constant outside pol's space into
  // the targets. Without --cv, fit computes SPEC §2-3 on the raw data unless asked otherwise.
  if (a.raw && a.scale_inputs) throw InvalidArgument("--raw and --scale-inputs both given: use one of them");
  options.scale_inputs = a.scale_inputs || (a.cv > 0 && !a.raw);
  options.standardize_targets = a.standardize_targets;
  options.solver = parse_solver_kind(a.solver);
  if (a.rank < 1) throw_invalid("--rank", ">= 1", std::to_string(a.rank));
  options.nystrom.rank = a.rank;
  options.nystrom.centres.method = parse_centre_selection(a.centres);
  options.nystrom.centres.seed = a.seed;
  if (a.pivot_pool < 0) throw_invalid("--pivot-pool", ">= 0 (0 = all samples)", std::to_string(a.pivot_pool));
  options.nystrom.centres.pivot_pool = a.pivot_pool;
  options.nystrom.tiles.tile_size = a.tile_size;
  options.nystrom.formulation = parse_nystrom_formulation(a.formulation);
  options.features.features = a.rank;
  options.features.seed = a.seed;
  options.features.pol = parse_pol_features(a.pol_features);
  if (options.solver == SolverKind::Nystrom) options.nystrom.validate();
  const bool sparse = options.solver == SolverKind::SparseLowRank;
  if (sparse) set_sparse_options(a, options);
  if (!sparse && (a.taper_radius != 0.0 || !a.taper_radius_grid.empty())) {
    throw InvalidArgument("--taper-radius and --taper-radius-grid need --solver sparse-lowrank");
  }
  if (options.solver == SolverKind::RandomFeatures) {
    std::string why;
    if (!options.features.is_valid(&why)) throw_invalid("--rank", "an even feature count >= 2 for --solver rff", std::to_string(a.rank));
  }
  CvOptions cv;
  if (a.cv > 0) {
    cv.kernel = kp.type;
    cv.ignore_q_options = auto_ignore ? std::vector<std::vector<int>>{{}, {1}} : std::vector<std::vector<int>>{kp.ignore_q};
    cv.folds = a.cv;
    cv.seed = a.seed;
    cv.tiles = options.exact.tiles;
    cv.lambda_path.backend = options.exact.backend;
    cv.lambda_path.method = parse_lambda_path_method(a.lambda_path.c_str());
    cv.grid.sigma = grid_from("--sigma-grid", a.sigma_grid, a.has_sigma, "--sigma", a.sigma);
    cv.grid.sigma_rbfs = grid_from("--sigma-rbfs-grid", a.sigma_rbfs_grid, a.has_sigma_rbfs, "--sigma-rbfs", a.sigma_rbfs);
    cv.grid.delta = grid_from("--delta-grid", a.delta_grid, a.has_delta, "--delta", a.delta);
    if (!a.lambda_grid.empty() && !lambdas.empty()) throw InvalidArgument("--lambda and --lambda-grid both given: use one of them");
    cv.grid.lambda = a.lambda_grid.empty() ? lambdas : parse_number_list("--lambda-grid", a.lambda_grid);
    if (!a.median_multiples.empty()) {
      cv.grid.median_multiples = parse_number_list("--sigma-grid-median", a.median_multiples);
      const bool mkl = kp.type == KernelType::Mkl;
      if (mkl ? !cv.grid.sigma_rbfs.empty() : !cv.grid.sigma.empty()) {
        throw InvalidArgument(std::string("--sigma-grid-median and ") + (mkl ? "--sigma-rbfs/--sigma-rbfs-grid" : "--sigma/--sigma-grid") +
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
  } else if (!a.sigma_grid.empty() || !a.sigma_rbfs_grid.empty() || !a.delta_grid.empty() || !a.lambda_grid.empty() ||
             !a.median_multiples.empty()) {
    throw InvalidArgument("the --*-grid options need --cv K");
  }
  apply_threads(a.threads);

  Stopwatch total;
  const Dataset train = read_dataset_csv(a.data, TauColumns::Required);
  const double read_seconds = total.seconds();
  kp.dof = train.dof;
  (void)Kernel(kp);  // validates the joint selection against N before the work starts
  if (a.cv > 0 && train.size() < a.cv) {
    throw_invalid("--cv", "at most n = " + std::to_string(train.size()) + " folds", std::to_string(a.cv));
  }

  Stopwatch fit_clock;
  FitResult result;
  CvResult cv_result;
  if (a.cv > 0 && sparse) {
    result = run_sparse_lowrank_cv(a, cv, options, train, auto_ignore);
  } else if (a.cv > 0) {
    Progress progress("cv");
    cv.progress = [&](int done, int all) { progress.update(done, all); };
    result = fit_model_cv(train, cv, options, &cv_result);
    progress.finish();
  } else {
    if (lambdas.size() != 1 && lambdas.size() != static_cast<std::size_t>(train.dof)) {
      throw_invalid("--lambda", "1 value or N = " + std::to_string(train.dof) + " values (one per joint)",
                    std::to_string(lambdas.size()) + " values");
    }
    for (double l : lambdas) options.joints.push_back({kp, l});
    result = fit_model(train, options);
  }
  if (result.status != Status::Successful) throw std::runtime_error(result.message);
  const double fit_seconds = fit_clock.seconds();
  save_model(a.model, result.model);

  if (a.cv > 0 && sparse) {
    std::printf("fit: %ld samples, N = %d, kernel %s, sparse + low-rank refit with the chosen parameters per joint, %ld %s centres%s%s\n",
                static_cast<long>(train.size()), train.dof, to_string(kp.type), static_cast<long>(result.rank),
                a.centres.c_str(), options.scale_inputs ? ", inputs scaled" : ", raw inputs",
                options.standardize_targets ? ", targets standardised" : ", raw targets");
  } else if (a.cv > 0) {
    print_cv_choice(cv_result, train, kp.type, auto_ignore, options.solver);
    std::printf("fit: %ld samples, N = %d, kernel %s, %s solver refit with the chosen parameters per joint%s%s\n",
                static_cast<long>(train.size()), train.dof, to_string(kp.type), to_string(options.solver),
                options.scale_inputs ? ", inputs scaled" : ", raw inputs",
                options.standardize_targets ? ", targets standardised" : ", raw targets");
  } else {
    std::string solver = "exact KRR";
    if (options.solver == SolverKind::Nystrom) {
      solver = "Nystrom KRR, " + std::to_string(result.rank) + " " + a.centres + " centres (seed " + std::to_string(a.seed) +
               "), jitter " + short_number(result.jitter) + ", " + to_string(result.formulation) + " formulation" +
               (result.condition_estimate > 0.0 ? " (cond(K_mm) ~ " + short_number(result.condition_estimate) + ")" : "");
    } else if (sparse) {
      solver = "sparse + low-rank KRR, " + std::to_string(result.rank) + " " + a.centres + " centres (seed " +
               std::to_string(a.seed) + "), taper radius " + short_number(a.taper_radius) + ", jitter " +
               short_number(result.jitter);
    } else if (options.solver == SolverKind::RandomFeatures) {
      solver = "random features, D = " + std::to_string(result.rank) + " (seed " + std::to_string(a.seed) + ")";
    }
    const std::string kernel = !result.model.parts.empty()        ? result.model.parts.front().kernel.describe()
                               : !result.model.sparse_parts.empty() ? result.model.sparse_parts.front().kernel.describe()
                                                                    : Kernel(result.model.feature_parts.front().map.kernel).describe();
    std::printf("fit: %ld samples, N = %d, kernel %s, %s, lambda %s%s%s\n", static_cast<long>(train.size()), train.dof,
                kernel.c_str(), solver.c_str(), a.lambda.c_str(), a.scale_inputs ? ", inputs scaled" : "",
                a.standardize_targets ? ", targets standardised" : "");
  }
  print_sparse_stats(result);
  std::printf("time: read %.3f s, fit %.3f s, total %.3f s\n", read_seconds, fit_seconds, total.seconds());
  std::printf("model written to %s\n", a.model.c_str());
}

}  // namespace

void add_fit_command(CLI::App& app) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* cmd = app.add_subcommand("fit", "Fit kernel ridge regression models (one per joint) to a data-set CSV");
  cmd->add_option("--data", args->data, "training CSV: q1..qN, qd1..qdN, qdd1..qddN, tau1..tauN")->required();
  cmd->add_option("--kernel", args->kernel, "pol | rbf | rbfs | mkl")->required();
  auto* sigma = cmd->add_option("--sigma", args->sigma, "sigma of pol, rbf or rbfs; mkl's pol sigma")->capture_default_str();
  auto* sigma_rbfs = cmd->add_option("--sigma-rbfs", args->sigma_rbfs, "mkl's rbfs sigma")->capture_default_str();
  auto* delta = cmd->add_option("--delta", args->delta, "mkl's weight delta in [0, 1]")->capture_default_str();
  cmd->add_option("--lambda", args->lambda,
                  "ridge lambda added to the Gram diagonal; one value or one per joint (a,b,...); required without --cv");
  cmd->add_option("--model", args->model, "output model file (.dkm)")->required();
  cmd->add_option("--ignore-q", args->ignore_q, "joints whose angle the kernel ignores, 1-based (e.g. 1); auto: CV tries with and without q1");
  cmd->add_flag("--scale-inputs", args->scale_inputs,
                "divide qd, qdd (rbf: also q) columns by their training standard deviation (default under --cv)");
  cmd->add_flag("--standardize-targets", args->standardize_targets, "learn (tau - mean) / std per joint");
  cmd->add_flag("--raw", args->raw,
                "with --cv: do not scale the inputs (under --cv, --scale-inputs is the default)");
  cmd->add_option("--threads", args->threads, "threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--tile-size", args->tile_size, "kernel tile size")->capture_default_str();
  cmd->add_option("--cholesky", args->cholesky, "tiled | lapack | eigen")->capture_default_str();
  cmd->add_option("--solver", args->solver, "exact | nystrom | rff (random features) | sparse-lowrank")->capture_default_str();
  cmd->add_option("--rank", args->rank, "nystrom, sparse-lowrank: number of centres m; rff: feature count D (even)")->capture_default_str();
  cmd->add_option("--taper-radius", args->taper_radius,
                  "sparse-lowrank: support radius r of the Wendland taper, in the kernel's input map (see docs/sparse-lowrank.md)");
  cmd->add_option("--taper-radius-grid", args->taper_radius_grid,
                  "sparse-lowrank --cv: grid of taper radii (a,b,...); default: radii with about 16, 64, 256 neighbours per sample");
  cmd->add_option("--taper-smoothness", args->taper_smoothness, "sparse-lowrank: Wendland smoothness k (0, 1, 2)")
      ->capture_default_str();
  cmd->add_option("--sparse-factorization", args->sparse_factorization,
                  "sparse-lowrank: CHOLMOD factor: auto | simplicial | supernodal")->capture_default_str();
  cmd->add_option("--max-factor-mib", args->max_factor_mib,
                  "sparse-lowrank: refuse a sparse factor above this size (MiB, 0 = no limit)")->capture_default_str();
  cmd->add_option("--centres", args->centres, "nystrom, sparse-lowrank centre selection: uniform | leverage | pivoted")
      ->capture_default_str();
  cmd->add_option("--pivot-pool", args->pivot_pool, "pivoted centres: candidate pool size (0 = all samples)")
      ->capture_default_str();
  cmd->add_option("--nystrom-formulation", args->formulation,
                  "auto (normal where its rounding is safe for cond(K_mm) and lambda, else whitened) | whitened "
                  "(B = K_nm L^-T per block, stable whatever cond(K_mm)) | normal (K_nm^T K_nm, half the flops); "
                  "see docs/solvers.md")
      ->capture_default_str();
  cmd->add_option("--pol-features", args->pol_features, "rff with pol/mkl: auto | exact | random feature map")
      ->capture_default_str();
  cmd->add_option("--cv", args->cv, "cross-validate with K folds over the grids (0 = off)")->capture_default_str();
  cmd->add_option("--sigma-grid", args->sigma_grid, "CV grid of --sigma (a,b,...); default: see docs/guide.md");
  cmd->add_option("--sigma-rbfs-grid", args->sigma_rbfs_grid, "CV grid of mkl's --sigma-rbfs");
  cmd->add_option("--sigma-grid-median", args->median_multiples,
                  "rbf/rbfs CV sigma grid (mkl: sigma-rbfs grid) as multiples of the median heuristic s (a,b,...; default 0.25,1,4,16; mkl 1,4)");
  cmd->add_option("--delta-grid", args->delta_grid, "CV grid of mkl's --delta");
  cmd->add_option("--lambda-grid", args->lambda_grid, "CV grid of --lambda");
  cmd->add_option("--seed", args->seed, "seed of the CV fold partition, the Nystrom centres or the random features")->capture_default_str();
  cmd->add_option("--lambda-path", args->lambda_path, "CV lambda path: pcg (one factorization preconditions CG) | refactor")
      ->capture_default_str();
  cmd->callback([args, sigma, sigma_rbfs, delta] {
    args->has_sigma = sigma->count() > 0;
    args->has_sigma_rbfs = sigma_rbfs->count() > 0;
    args->has_delta = delta->count() > 0;
    run_fit(*args);
  });
}

}  // namespace dynkern::cli
