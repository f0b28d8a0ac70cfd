// dynkern fit: kernel ridge regression on a data-set CSV, written to a model file.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"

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
  int threads = 0;
  long tile_size = 128;
  std::string cholesky = "recursive";
  std::string solver = "exact";
  long rank = 1000;
  std::string centres = "uniform";
  unsigned long long seed = 0;
  long pivot_pool = 20000;
  std::string pol_features = "auto";
};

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
  const std::vector<double> lambdas = parse_number_list("--lambda", a.lambda);
  for (double l : lambdas) require_non_negative("--lambda", l);
  if (!a.ignore_q.empty()) kp.ignore_q = parse_int_list("--ignore-q", a.ignore_q);
  if (a.tile_size < 1) throw_invalid("--tile-size", ">= 1", std::to_string(a.tile_size));
  FitOptions options;
  options.exact.backend = parse_cholesky_backend(a.cholesky.c_str());
  options.exact.tiles.tile_size = a.tile_size;
  options.scale_inputs = a.scale_inputs;
  options.standardize_targets = a.standardize_targets;
  options.solver = parse_solver_kind(a.solver);
  if (a.rank < 1) throw_invalid("--rank", ">= 1", std::to_string(a.rank));
  options.nystrom.rank = a.rank;
  options.nystrom.centres.method = parse_centre_selection(a.centres);
  options.nystrom.centres.seed = a.seed;
  if (a.pivot_pool < 0) throw_invalid("--pivot-pool", ">= 0 (0 = all samples)", std::to_string(a.pivot_pool));
  options.nystrom.centres.pivot_pool = a.pivot_pool;
  options.nystrom.tiles.tile_size = a.tile_size;
  options.features.features = a.rank;
  options.features.seed = a.seed;
  options.features.pol = parse_pol_features(a.pol_features);
  if (options.solver == SolverKind::Nystrom) options.nystrom.validate();
  if (options.solver == SolverKind::RandomFeatures) {
    std::string why;
    if (!options.features.is_valid(&why)) throw_invalid("--rank", "an even feature count >= 2 for --solver rff", std::to_string(a.rank));
  }
  apply_threads(a.threads);

  Stopwatch total;
  const Dataset train = read_dataset_csv(a.data, TauColumns::Required);
  const double read_seconds = total.seconds();
  kp.dof = train.dof;
  if (lambdas.size() != 1 && lambdas.size() != static_cast<std::size_t>(train.dof)) {
    throw_invalid("--lambda", "1 value or N = " + std::to_string(train.dof) + " values (one per joint)",
                  std::to_string(lambdas.size()) + " values");
  }
  for (std::size_t j = 0; j < lambdas.size(); ++j) options.joints.push_back({kp, lambdas[j]});
  (void)Kernel(kp);  // validates the joint selection against N before the work starts

  Stopwatch fit_clock;
  FitResult result = fit_model(train, options);
  if (result.status != Status::Successful) throw std::runtime_error(result.message);
  const double fit_seconds = fit_clock.seconds();
  save_model(a.model, result.model);

  std::string solver = "exact KRR";
  if (options.solver == SolverKind::Nystrom) {
    solver = "Nystrom KRR, " + std::to_string(result.rank) + " " + a.centres + " centres (seed " + std::to_string(a.seed) +
             "), jitter " + short_number(result.jitter);
  } else if (options.solver == SolverKind::RandomFeatures) {
    solver = "random features, D = " + std::to_string(result.rank) + " (seed " + std::to_string(a.seed) + ")";
  }
  const std::string kernel = result.model.parts.empty() ? Kernel(result.model.feature_parts.front().map.kernel).describe()
                                                        : result.model.parts.front().kernel.describe();
  std::printf("fit: %ld samples, N = %d, kernel %s, %s, lambda %s%s%s\n", static_cast<long>(train.size()), train.dof,
              kernel.c_str(), solver.c_str(), a.lambda.c_str(), a.scale_inputs ? ", inputs scaled" : "",
              a.standardize_targets ? ", targets standardised" : "");
  std::printf("time: read %.3f s, fit %.3f s, total %.3f s\n", read_seconds, fit_seconds, total.seconds());
  std::printf("model written to %s\n", a.model.c_str());
}

}  // namespace

void add_fit_command(CLI::App& app) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* cmd = app.add_subcommand("fit", "Fit kernel ridge regression models (one per joint) to a data-set CSV");
  cmd->add_option("--data", args->data, "training CSV: q1..qN, qd1..qdN, qdd1..qddN, tau1..tauN")->required();
  cmd->add_option("--kernel", args->kernel, "pol | rbf | rbfs | mkl")->required();
  cmd->add_option("--sigma", args->sigma, "sigma of pol, rbf or rbfs; mkl's pol sigma")->capture_default_str();
  cmd->add_option("--sigma-rbfs", args->sigma_rbfs, "mkl's rbfs sigma")->capture_default_str();
  cmd->add_option("--delta", args->delta, "mkl's weight delta in [0, 1]")->capture_default_str();
  cmd->add_option("--lambda", args->lambda, "ridge lambda added to the Gram diagonal; one value or one per joint (a,b,...)")
      ->required();
  cmd->add_option("--model", args->model, "output model file (.dkm)")->required();
  cmd->add_option("--ignore-q", args->ignore_q, "joints whose angle the kernel ignores, 1-based (e.g. 1)");
  cmd->add_flag("--scale-inputs", args->scale_inputs,
                "divide qd, qdd (rbf: also q) columns by their training standard deviation");
  cmd->add_flag("--standardize-targets", args->standardize_targets, "learn (tau - mean) / std per joint");
  cmd->add_option("--threads", args->threads, "threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--tile-size", args->tile_size, "kernel tile size")->capture_default_str();
  cmd->add_option("--cholesky", args->cholesky, "recursive | lapack | eigen")->capture_default_str();
  cmd->add_option("--solver", args->solver, "exact | nystrom | rff (random features)")->capture_default_str();
  cmd->add_option("--rank", args->rank, "nystrom: number of centres m; rff: feature count D (even)")->capture_default_str();
  cmd->add_option("--centres", args->centres, "nystrom centre selection: uniform | leverage | pivoted")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "seed of the centre selection or the random features")->capture_default_str();
  cmd->add_option("--pivot-pool", args->pivot_pool, "pivoted centres: candidate pool size (0 = all samples)")
      ->capture_default_str();
  cmd->add_option("--pol-features", args->pol_features, "rff with pol/mkl: auto | exact | random feature map")
      ->capture_default_str();
  cmd->callback([args] { run_fit(*args); });
}

}  // namespace dynkern::cli
