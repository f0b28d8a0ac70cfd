// dynkern fit: kernel ridge regression on a data-set CSV, written to a model file.
//
// A thin layer: flags become the library's options (FitOptions: solver and
// preprocessing; JointSpec: per-joint values; CvOptions), which the library
// validates before any data are read; the results are printed through one
// path (the CV table, then one line per fitted part).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "files.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/distributed/data.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/selection/cv.hpp"
#include "layout.hpp"
#include "mean_options.hpp"
#include "progress.hpp"
#include "robot_options.hpp"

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
  bool store_variance = false;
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
  std::string cv_split = "auto";
  std::string sigma_grid, sigma_rbfs_grid, delta_grid, lambda_grid, median_multiples;
  std::uint64_t seed = 0;
  std::string lambda_path = "pcg";
  // the physics mean
  std::string mean;
  std::string mean_fit = "backfit";
  CLI::Option* mean_fit_option = nullptr;
  RobotOptions robot;
  MeanArgs mean_args;
  // which options were given explicitly
  bool has_sigma = false, has_sigma_rbfs = false, has_delta = false, has_rank = false, has_taper_radius = false;
};

std::string number_list(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ",") + short_number(x);
  return s;
}

std::string joint_list(const std::vector<int>& v) {
  if (v.empty()) return "-";
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return s;
}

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

// --kernel none: only the physics mean, so no kernel's flags.
bool no_kernel(const FitArgs& a) { return a.kernel == "none"; }

// The mean's flags: --mean rbd needs --robot, and its options need --mean.
void check_mean_flags(const FitArgs& a) {
  if (!a.mean.empty() && a.mean != "rbd") throw_invalid("--mean", "rbd (the rigid-body dynamics of --robot)", "'" + a.mean + "'");
  const bool mean = a.mean == "rbd";
  if (mean && !has_robot(a.robot)) throw_invalid("--mean rbd", "--robot FILE (the robot's URDF or JSON)", "no --robot");
  if (!mean && has_robot(a.robot)) throw InvalidArgument("--robot needs --mean rbd (fit uses a robot only for its physics mean)");
  if (!mean && a.mean_args.any_given()) throw InvalidArgument("--mean-terms, --mean-consistency and --mean-prior need --mean rbd");
  if (!mean && a.mean_fit_option != nullptr && a.mean_fit_option->count() > 0) {
    throw InvalidArgument("--mean-fit needs --mean rbd");
  }
  if (mean) (void)parse_mean_fitting(a.mean_fit, "--mean-fit");
  if (!mean && no_kernel(a)) throw InvalidArgument("--kernel none needs --mean rbd (a model of the physics alone)");
  if (no_kernel(a) && (!a.lambda.empty() || !a.lambda_grid.empty() || !a.sigma_grid.empty() || a.has_sigma ||
                       a.has_rank || a.solver != "exact")) {
    throw InvalidArgument("--kernel none takes no kernel or solver options (--lambda, --sigma, --solver, --rank, grids)");
  }
}

// Flags that belong to another kernel, solver or mode are refused rather than ignored.
void check_flag_combinations(const FitArgs& a, KernelType type, SolverKind solver) {
  if (a.cv < 0 || a.cv == 1) throw_invalid("--cv", "a number of folds >= 2 (0 = no cross-validation)", std::to_string(a.cv));
  if (no_kernel(a)) return;
  const bool mkl = type == KernelType::Mkl;
  if (!mkl && (a.has_delta || !a.delta_grid.empty())) throw InvalidArgument("--delta and --delta-grid need --kernel mkl");
  if (!mkl && (a.has_sigma_rbfs || !a.sigma_rbfs_grid.empty())) {
    throw InvalidArgument("--sigma-rbfs and --sigma-rbfs-grid need --kernel mkl (pol, rbf and rbfs take --sigma)");
  }
  if (a.has_rank && solver == SolverKind::Exact) throw InvalidArgument("--rank needs --solver nystrom, rff or sparse-lowrank");
  const bool sparse = solver == SolverKind::SparseLowRank;
  if (!sparse && (a.has_taper_radius || !a.taper_radius_grid.empty())) {
    throw InvalidArgument("--taper-radius and --taper-radius-grid need --solver sparse-lowrank");
  }
  if (sparse && a.cv == 0 && !a.has_taper_radius) {
    throw InvalidArgument("--taper-radius is required with --solver sparse-lowrank (or cross-validate with --cv K)");
  }
  if (a.cv == 0) {
    if (a.lambda.empty()) throw InvalidArgument("--lambda is required (or cross-validate with --cv K)");
    if (a.ignore_q == "auto") throw InvalidArgument("--ignore-q auto needs --cv K (cross-validation decides it)");
    if (a.raw) throw InvalidArgument("--raw needs --cv K (without --cv, fit is raw unless a scaling flag is given)");
    if (!a.sigma_grid.empty() || !a.sigma_rbfs_grid.empty() || !a.delta_grid.empty() || !a.lambda_grid.empty() ||
        !a.median_multiples.empty() || !a.taper_radius_grid.empty()) {
      throw InvalidArgument("the --*-grid options need --cv K");
    }
  }
  if (a.raw && a.scale_inputs) throw InvalidArgument("--raw and --scale-inputs both given: use one of them");
}

// The solver, its settings and the preprocessing (FitOptions without the joint specs).
FitOptions fit_options(const FitArgs& a) {
  FitOptions o;
  o.solver = parse_solver_kind(a.solver);
  o.exact.backend = parse_cholesky_backend(a.cholesky.c_str());
  o.exact.tiles.tile_size = a.tile_size;
  CentreOptions centres;
  centres.method = parse_centre_selection(a.centres);
  centres.seed = a.seed;
  centres.pivot_pool = a.pivot_pool;
  o.nystrom.rank = a.rank;
  o.nystrom.centres = centres;
  o.nystrom.tiles.tile_size = a.tile_size;
  o.nystrom.formulation = parse_nystrom_formulation(a.formulation);
  o.features.features = a.rank;
  o.features.seed = a.seed;
  o.features.pol = parse_pol_features(a.pol_features);
  o.sparse.rank = a.rank;
  o.sparse.centres = centres;
  o.sparse.tiles.tile_size = a.tile_size;
  o.sparse.taper_smoothness = a.taper_smoothness;
  o.sparse.factorization = parse_sparse_factorization(a.sparse_factorization);
  o.sparse.max_factor_bytes = a.max_factor_mib * 1024.0 * 1024.0;
  // Under --cv the inputs are scaled unless --raw (it helps every kernel on real robot data, and
  // keeps pol's function space: docs/real-data.md). Target standardisation stays opt-in: it made
  // no measurable difference there, and its centring puts a constant outside pol's space into
  // the targets. Without --cv, fit computes SPEC §2-3 on the raw data unless asked otherwise.
  o.scale_inputs = a.scale_inputs || (a.cv > 0 && !a.raw);
  o.standardize_targets = a.standardize_targets;
  o.store_variance = a.store_variance;
  return o;
}

KernelParams kernel_params(const FitArgs& a) {
  KernelParams kp;
  kp.type = parse_kernel_type(a.kernel);
  kp.sigma = a.sigma;
  kp.sigma_rbfs = a.sigma_rbfs;
  kp.delta = a.delta;
  if (!a.ignore_q.empty() && a.ignore_q != "auto") kp.ignore_q = parse_int_list("--ignore-q", a.ignore_q);
  return kp;
}

CvOptions cv_options(const FitArgs& a, const KernelParams& kp, const std::vector<double>& lambdas) {
  CvOptions cv;
  cv.kernel = kp.type;
  cv.ignore_q_options = a.ignore_q == "auto" ? std::vector<std::vector<int>>{{}, {1}} : std::vector<std::vector<int>>{kp.ignore_q};
  cv.folds = a.cv;
  cv.seed = a.seed;
  cv.split = parse_cv_split(a.cv_split);
  cv.lambda_path.backend = parse_cholesky_backend(a.cholesky.c_str());
  cv.lambda_path.method = parse_lambda_path_method(a.lambda_path.c_str());
  cv.grid.sigma = grid_from("--sigma-grid", a.sigma_grid, a.has_sigma, "--sigma", a.sigma);
  cv.grid.sigma_rbfs = grid_from("--sigma-rbfs-grid", a.sigma_rbfs_grid, a.has_sigma_rbfs, "--sigma-rbfs", a.sigma_rbfs);
  cv.grid.delta = grid_from("--delta-grid", a.delta_grid, a.has_delta, "--delta", a.delta);
  if (!a.lambda_grid.empty() && !lambdas.empty()) throw InvalidArgument("--lambda and --lambda-grid both given: use one of them");
  cv.grid.lambda = a.lambda_grid.empty() ? lambdas : parse_number_list("--lambda-grid", a.lambda_grid);
  cv.grid.taper_radius = grid_from("--taper-radius-grid", a.taper_radius_grid, a.has_taper_radius, "--taper-radius",
                                   a.taper_radius);
  if (!a.median_multiples.empty()) cv.grid.median_multiples = parse_number_list("--sigma-grid-median", a.median_multiples);
  cv.grid.validate(kp.type);  // the given grids; the empty ones get data-dependent defaults later
  return cv;
}

// The CV table: one line per joint with its choice (the columns of the
// kernel and the solver: sigma [sigma_rbfs delta] lambda [taper_radius]
// validation_mse [ignore_q]).
void print_cv(const CvResult& r, int dof, int folds, bool general, bool show_ignore) {
  std::string stats;
  const CvStats& s = r.stats;
  if (r.solver == SolverKind::Exact) {
    stats = "; lambda path: " + std::to_string(s.factorizations) + " factorizations, " + std::to_string(s.cg_solves) +
            " CG solves (" + std::to_string(s.cg_iterations) + " iterations, " + std::to_string(s.cg_fallbacks) +
            " fallbacks)";
  } else if (r.solver == SolverKind::SparseLowRank) {
    stats = "; " + std::to_string(s.analyses) + " symbolic analyses, " + std::to_string(s.factorizations) +
            " numeric factorizations, " + std::to_string(s.failures) + " failed systems";
  } else {
    stats = " (all folds and lambdas from one pass per candidate)";
  }
  std::printf("cross-validation: %zu candidates, %d folds, %s solver%s\n", r.candidates.size(), folds,
              to_string(r.solver), stats.c_str());
  std::printf("folds: %s (%s)\n", to_string(r.split), r.split_reason.c_str());
  const bool mkl = !r.candidates.empty() && r.candidates.front().kernel.type == KernelType::Mkl;
  const bool radius = r.solver == SolverKind::SparseLowRank;
  std::printf("%-6s %12s", "joint", "sigma");
  if (mkl) std::printf(" %12s %12s", "sigma_rbfs", "delta");
  std::printf(" %12s", "lambda");
  if (radius) std::printf(" %12s", "taper_radius");
  std::printf(" %16s%s\n", "validation_mse", show_ignore ? "  ignore_q" : "");
  for (int j = 0; j < dof; ++j) {
    const CvCandidate& c = r.candidates[static_cast<std::size_t>(r.best[static_cast<std::size_t>(j)])];
    std::printf("%-6s %12.5g", output_column(general, j).c_str(), c.kernel.sigma);
    if (mkl) std::printf(" %12.5g %12.5g", c.kernel.sigma_rbfs, c.kernel.delta);
    std::printf(" %12.5g", c.lambda);
    if (radius) std::printf(" %12.5g", c.taper_radius);
    std::printf(" %16.6e%s\n", c.mse[j], show_ignore ? ("  " + joint_list(c.kernel.ignore_q)).c_str() : "");
  }
}

// One line per part (what its solver did), then the preprocessing.
void print_fit(const FitResult& r, Index samples, const Dataset& train, const FitOptions& o, bool cv,
               const std::string& seeds) {
  const std::string shape = train.general() ? "d = " + std::to_string(train.X.cols()) + ", k = " +
                                                  std::to_string(train.outputs())
                                            : "N = " + std::to_string(train.dof);
  std::printf("fit: %ld samples, %s, %s solver%s%s%s%s\n", static_cast<long>(samples), shape.c_str(),
              to_string(o.solver), cv ? ", refit with the chosen parameters per joint" : "", seeds.c_str(),
              o.scale_inputs ? ", inputs scaled" : ", raw inputs",
              o.standardize_targets ? ", targets standardised" : ", raw targets");
  for (std::size_t p = 0; p < r.parts.size(); ++p) {
    const PartSummary& s = r.parts[p];
    std::vector<int> joints;
    for (int j : s.joints) joints.push_back(j + 1);
    const std::vector<std::string> lines = s.describe();
    std::printf("part %zu (%s %s): %s, %s\n", p + 1, train.general() ? "outputs" : "joints", joint_list(joints).c_str(),
                s.kernel.c_str(), lines.front().c_str());
    for (std::size_t l = 1; l < lines.size(); ++l) std::printf("  %s\n", lines[l].c_str());
  }
  // The Gaussian-process reading (SPEC §8): s² per joint and the noise std √(s²λ), torque units.
  const Vector s2 = r.model.signal_variance();
  const Vector noise = r.model.noise_variance();
  std::string signal_text, noise_text;
  for (int j = 0; j < train.dof; ++j) {
    signal_text += (j ? "," : "") + short_number(s2[j]);
    noise_text += (j ? "," : "") + short_number(std::sqrt(noise[j]));
  }
  std::printf("variance: signal s^2 %s; noise std %s; %s\n", signal_text.c_str(), noise_text.c_str(),
              r.model.has_variance() ? "factors stored (predict --std)"
                                     : "factors not stored (fit --store-variance for predict --std)");
}

// The physics mean of --mean rbd (the robot checked against the data's N).
MeanOptions mean_options(const FitArgs& a, const RobotModel& robot, const Dataset& train) {
  require_robot_dof(a.robot, robot, train.dof, "the N of " + a.data);
  MeanOptions m;
  m.robot = robot;
  m.identify = identify_options(a.mean_args);
  if (a.cv > 0) m.identify.folds = a.cv;  // the prior's weight: contiguous CV over as many blocks
  m.fitting = parse_mean_fitting(a.mean_fit, "--mean-fit");
  return m;
}

// The fit (with the CV's progress line when `cv` is given), over the ranks
// when there are several; its failure is the same exception on every rank.
FitResult fit_with_flags(const distributed::Communicator& world, const distributed::LocalDataset& local, CvOptions* cv,
                         const FitOptions& options, CvResult& cv_result) {
  const bool spread = world.size() > 1;
  FitResult result;
  if (cv != nullptr) {
    Progress progress("cv");
    if (world.rank() == 0) cv->progress = [&](int done, int all) { progress.update(done, all); };
    result = spread ? fit_model_cv(local, *cv, options, &cv_result) : fit_model_cv(local.data, *cv, options, &cv_result);
    if (world.rank() == 0) progress.finish();
    cv->progress = nullptr;  // it refers to `progress`
  } else {
    result = spread ? fit_model(local, options) : fit_model(local.data, options);
  }
  world.run([&] {  // the same outcome on every rank
    if (result.status != Status::Successful) throw std::runtime_error(result.message);
  });
  return result;
}

void run_fit(const FitArgs& a) {
  // Everything is checked before any data are read.
  check_mean_flags(a);
  const bool kernel = !no_kernel(a);
  const KernelParams kp = kernel ? kernel_params(a) : KernelParams{};
  FitOptions options = fit_options(a);
  check_flag_combinations(a, kp.type, options.solver);
  const std::vector<double> lambdas = a.lambda.empty() ? std::vector<double>{} : parse_number_list("--lambda", a.lambda);
  CvOptions cv;
  validate_flags([&] {
    if (a.mean == "rbd") (void)identify_options(a.mean_args);
    if (kernel && a.cv > 0) {
      cv = cv_options(a, kp, lambdas);
    } else {
      for (double l : lambdas) options.joints.push_back({kp, l, a.taper_radius});
    }
    options.validate();
  });
  // Under mpirun every rank reads its own rows (CSV byte range or HDF5
  // hyperslab) and the fit runs over all ranks; rank 0 prints and writes the
  // model (docs/distributed.md). With one process: the whole file, as always.
  const distributed::Communicator& world = distributed::world();
  world.run([&] {
    CommandFiles files;
    files.input("--data", a.data).output("--model", a.model);
    if (a.mean == "rbd") files.input("--robot", a.robot.robot);
    files.check();
  });
  std::optional<RobotModel> robot;  // every rank reads it; the mean itself is fitted on one process
  world.run([&] {
    if (a.mean == "rbd") robot = load_robot_option(a.robot);
  });
  apply_threads(a.threads);

  Stopwatch total;
  const distributed::LocalDataset local = distributed::read_dataset(world, a.data, TauColumns::Required);
  const Dataset& train = local.data;
  const Index samples = local.rows.total;
  const double read_seconds = total.seconds();
  world.run([&] {
    if (kernel) check_kernel_fits_layout(train, a.kernel, !a.ignore_q.empty(), a.data);
    if (robot) options.mean = mean_options(a, *robot, train);
    if (kernel && a.cv == 0 && lambdas.size() != 1 && lambdas.size() != static_cast<std::size_t>(train.outputs())) {
      throw_invalid("--lambda",
                    "1 value or " + std::string(train.general() ? "k = " : "N = ") + std::to_string(train.outputs()) +
                        " values (one per " + (train.general() ? "output)" : "joint)"),
                    std::to_string(lambdas.size()) + " values");
    }
    if (a.cv > samples) throw_invalid("--cv", "at most n = " + std::to_string(samples) + " folds", std::to_string(a.cv));
  });

  Stopwatch fit_clock;
  CvResult cv_result;
  const bool spread = world.size() > 1;
  const FitResult result = fit_with_flags(world, local, kernel && a.cv > 0 ? &cv : nullptr, options, cv_result);
  const double fit_seconds = fit_clock.seconds();
  world.run([&] {
    if (world.rank() == 0) save_model(a.model, result.model);
  });

  if (kernel && a.cv > 0) print_cv(cv_result, train.outputs(), a.cv, train.general(), a.ignore_q == "auto");
  if (result.mean) std::printf("%s\n", describe_mean(*result.mean).c_str());
  const std::string seeds = options.solver == SolverKind::Exact ? "" : ", " + a.centres + " centres, seed " + std::to_string(a.seed);
  if (kernel) {
    print_fit(result, samples, train, options, a.cv > 0,
              options.solver == SolverKind::RandomFeatures ? ", seed " + std::to_string(a.seed) : seeds);
    if (a.cv == 0) std::printf("lambda %s\n", a.lambda.c_str());
  }
  if (spread) std::printf("processes: %d (each its own rows)\n", world.size());
  std::printf("time: read %.3f s, fit %.3f s, total %.3f s\n", read_seconds, fit_seconds, total.seconds());
  std::printf("model written to %s\n", a.model.c_str());
}

}  // namespace

void add_fit_command(CLI::App& app) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* cmd = app.add_subcommand("fit", "Fit kernel ridge regression models (one per joint) to a data-set CSV");
  cmd->add_option("--data", args->data,
                  "training CSV: q1..qN, qd1..qdN, qdd1..qddN, tau1..tauN, or general data x1..xd, y1..yk (rbf only); "
                  "or HDF5 (.h5: datasets q, qd, qdd, tau)")
      ->required();
  cmd->add_option("--kernel", args->kernel, "pol | rbf | rbfs | mkl | none (with --mean rbd: the physics alone)")
      ->required();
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
  cmd->add_flag("--store-variance", args->store_variance,
                "keep the factors of the predictive variance in the model (predict --std, --interval); exact: n^2/2 "
                "doubles per distinct lambda in the file, nystrom/sparse-lowrank: m^2, rff: D^2 (docs/uncertainty.md)");
  cmd->add_flag("--raw", args->raw,
                "with --cv: do not scale the inputs (under --cv, --scale-inputs is the default)");
  cmd->add_option("--threads", args->threads, "threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--tile-size", args->tile_size, "kernel tile size")->capture_default_str();
  cmd->add_option("--cholesky", args->cholesky, "tiled | lapack | eigen")->capture_default_str();
  cmd->add_option("--solver", args->solver, "exact | nystrom | rff (random features) | sparse-lowrank")->capture_default_str();
  auto* rank = cmd->add_option("--rank", args->rank, "nystrom, sparse-lowrank: number of centres m; rff: feature count D (even)")
                   ->capture_default_str();
  auto* radius = cmd->add_option("--taper-radius", args->taper_radius,
                                 "sparse-lowrank: support radius r of the Wendland taper, in the kernel's input map (see "
                                 "docs/sparse-lowrank.md); required without --cv");
  cmd->add_option("--taper-radius-grid", args->taper_radius_grid,
                  "sparse-lowrank --cv: grid of taper radii (a,b,...); default: radii with about " +
                      number_list(kDefaultTaperNeighbours) + " neighbours per sample");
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
  cmd->add_option("--cv-split", args->cv_split,
                  "how the rows are dealt into folds: auto (contiguous blocks when consecutive rows are much closer "
                  "than random pairs, a time series; random folds otherwise) | random | contiguous (K blocks of "
                  "consecutive rows in file order)")
      ->capture_default_str();
  cmd->add_option("--sigma-grid", args->sigma_grid,
                  "CV grid of --sigma (a,b,...); default: pol " + number_list(kDefaultPolSigmaGrid) + ", mkl " +
                      number_list(kDefaultMklPolSigmaGrid) + ", rbf/rbfs the median multiples (see --sigma-grid-median)");
  cmd->add_option("--sigma-rbfs-grid", args->sigma_rbfs_grid, "CV grid of mkl's --sigma-rbfs");
  cmd->add_option("--sigma-grid-median", args->median_multiples,
                  "rbf/rbfs CV sigma grid (mkl: sigma-rbfs grid) as multiples of the median heuristic s (a,b,...; default " +
                      number_list(kDefaultMedianMultiples) + "; mkl " + number_list(kDefaultMklMedianMultiples) + ")");
  cmd->add_option("--delta-grid", args->delta_grid,
                  "CV grid of mkl's --delta (default " + number_list(kDefaultMklDeltaGrid) + ")");
  cmd->add_option("--lambda-grid", args->lambda_grid, "CV grid of --lambda (default " + number_list(kDefaultLambdaGrid) + ")");
  cmd->add_option("--seed", args->seed, "seed of the CV fold partition, the Nystrom centres or the random features")->capture_default_str();
  cmd->add_option("--mean", args->mean,
                  "rbd: add the robot's rigid-body dynamics tau = Y(q, qd, qdd) pi under the kernel (docs/guide.md)");
  args->mean_fit_option =
      cmd->add_option("--mean-fit", args->mean_fit,
                      "backfit: pi identified alone, the kernel fitted to its residual | joint: pi and the kernel "
                      "parts at one optimum (generalised least squares for pi; docs/guide.md)")
          ->capture_default_str();
  add_robot_options(cmd, args->robot, "the robot of --mean rbd (dynkern JSON or URDF)");
  add_mean_options(cmd, args->mean_args, "contiguous CV: --cv K blocks, else 5");
  cmd->add_option("--lambda-path", args->lambda_path, "CV lambda path: pcg (one factorization preconditions CG) | refactor")
      ->capture_default_str();
  cmd->callback([args, sigma, sigma_rbfs, delta, rank, radius] {
    args->has_sigma = sigma->count() > 0;
    args->has_sigma_rbfs = sigma_rbfs->count() > 0;
    args->has_delta = delta->count() > 0;
    args->has_rank = rank->count() > 0;
    args->has_taper_radius = radius->count() > 0;
    run_fit(*args);
  });
}

}  // namespace dynkern::cli
