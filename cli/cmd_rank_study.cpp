// dynkern rank-study: accuracy, kernel approximation error, time and memory of
// the low-rank solvers against their rank, one child process per configuration.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "files.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/metrics.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/solvers/centres.hpp"
#include "embedded_plot_rank_study.hpp"
#include "process.hpp"

namespace dynkern::cli {

namespace {

// Options shared by the study and its per-configuration worker.
struct StudyArgs {
  std::string data;
  std::string test;
  std::string kernel;
  double sigma = 1.0;
  double sigma_rbfs = 1.0;
  double delta = 0.5;
  std::string lambda;
  std::string ignore_q;
  bool scale_inputs = false;
  bool standardize_targets = false;
  int threads = 0;
  unsigned long long seed = 0;
  long error_sample = 1000;
  std::string pol_features = "auto";
  std::string taper_radius;  // sparse-lowrank: one radius (worker) or a list (study)
  int taper_smoothness = 1;
  // study only
  bool has_delta = false, has_sigma_rbfs = false;  // given explicitly (the worker always gets them)
  std::string ranks;
  std::string solvers = "nystrom,rff";
  std::string centres = "uniform";
  int repeats = 1;
  long exact_max = 20000;
  std::string out;
  std::string python = default_python();
  bool no_plots = false;
  // worker only
  std::string solver;
  std::string centre;
  long rank = 0;
  int repeat = 0;
};

void add_kernel_options(CLI::App* cmd, StudyArgs& a) {
  cmd->add_option("--data", a.data, "training CSV (with tau)")->required();
  cmd->add_option("--test", a.test, "test CSV (with tau)")->required();
  cmd->add_option("--kernel", a.kernel, "pol | rbf | rbfs | mkl")->required();
  cmd->add_option("--sigma", a.sigma, "sigma of pol, rbf or rbfs; mkl's pol sigma")->capture_default_str();
  cmd->add_option("--sigma-rbfs", a.sigma_rbfs, "mkl's rbfs sigma")->capture_default_str();
  cmd->add_option("--delta", a.delta, "mkl's weight delta in [0, 1]")->capture_default_str();
  cmd->add_option("--lambda", a.lambda, "ridge lambda; one value or one per joint")->required();
  cmd->add_option("--ignore-q", a.ignore_q, "joints whose angle the kernel ignores, 1-based");
  cmd->add_flag("--scale-inputs", a.scale_inputs, "divide qd, qdd (rbf: also q) by their training std");
  cmd->add_flag("--standardize-targets", a.standardize_targets, "learn (tau - mean) / std per joint");
  cmd->add_option("--threads", a.threads, "threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--seed", a.seed, "base seed; repeat r uses seed + r")->capture_default_str();
  cmd->add_option("--error-sample", a.error_sample, "training points of the fixed kernel-error subsample")
      ->capture_default_str();
  cmd->add_option("--pol-features", a.pol_features, "rff with pol/mkl: auto | exact | random")->capture_default_str();
  cmd->add_option("--taper-smoothness", a.taper_smoothness, "sparse-lowrank: Wendland smoothness k (0, 1, 2)")
      ->capture_default_str();
}

FitOptions fit_options(const StudyArgs& a, int dof, const std::string& solver, const std::string& centre, long rank,
                       int repeat) {
  KernelParams kp;
  kp.type = parse_kernel_type(a.kernel);
  kp.dof = dof;
  kp.sigma = a.sigma;
  kp.sigma_rbfs = a.sigma_rbfs;
  kp.delta = a.delta;
  if (!a.ignore_q.empty()) kp.ignore_q = parse_int_list("--ignore-q", a.ignore_q);
  const std::vector<double> lambdas = parse_number_list("--lambda", a.lambda);
  if (lambdas.size() != 1 && lambdas.size() != static_cast<std::size_t>(dof)) {
    throw_invalid("--lambda", "1 value or N = " + std::to_string(dof) + " values", std::to_string(lambdas.size()));
  }
  FitOptions o;
  for (double l : lambdas) {
    require_non_negative("--lambda", l);
    o.joints.push_back({kp, l});
  }
  o.scale_inputs = a.scale_inputs;
  o.standardize_targets = a.standardize_targets;
  o.solver = parse_solver_kind(solver);
  const std::uint64_t seed = a.seed + static_cast<std::uint64_t>(repeat);
  o.nystrom.rank = rank;
  o.nystrom.centres.method = parse_centre_selection(centre == "none" ? "uniform" : centre);
  o.nystrom.centres.seed = seed;
  o.features.features = rank;
  o.features.seed = seed;
  o.features.pol = parse_pol_features(a.pol_features);
  o.sparse.rank = rank;
  o.sparse.centres = o.nystrom.centres;
  o.sparse.taper_smoothness = a.taper_smoothness;
  if (o.solver == SolverKind::SparseLowRank) {
    const std::vector<double> r = parse_number_list("--taper-radius", a.taper_radius);
    if (r.size() != 1) throw_invalid("--taper-radius", "one radius per configuration", a.taper_radius);
    for (JointSpec& spec : o.joints) spec.taper_radius = r.front();
  }
  return o;
}

// One configuration: fit, predict the test set, kernel error on the fixed
// subsample; prints "test_rms,kernel_rel_error,fit_seconds,predict_us".
void run_worker(const StudyArgs& a) {
  apply_threads(a.threads);
  const Dataset train = read_dataset_csv(a.data, TauColumns::Required);
  const Dataset test = read_dataset_csv(a.test, TauColumns::Required);
  if (test.dof != train.dof) throw DataError(a.test + ": N differs from the training data's");
  const FitOptions o = fit_options(a, train.dof, a.solver, a.centre, a.rank, a.repeat);
  Stopwatch fit_clock;
  const FitResult r = fit_model(train, o);
  const double fit_seconds = fit_clock.seconds();
  if (r.status != Status::Successful) throw std::runtime_error(r.message);
  Stopwatch predict_clock;
  const Matrix predicted = r.model.predict(test.X);
  const double predict_us = 1e6 * predict_clock.seconds() / static_cast<double>(test.size());
  const double rms = prediction_errors(predicted, test.tau).rms_all;
  // The fixed subsample: independent of the solver, the rank and the repeat.
  const Index s = std::min<Index>(train.size(), a.error_sample);
  const std::vector<Index> idx = uniform_centres(train.size(), s, 0x5eed);
  const Matrix sample = r.model.input.apply(train.X(idx, Eigen::all));
  const double kernel_error = make_solver(o)->kernel_error(r.model.parts.front(), sample);
  std::printf("%.17g,%.17g,%.17g,%.17g\n", rms, kernel_error, fit_seconds, predict_us);
}

struct Row {
  std::string solver, centres;
  long rank = 0;
  std::string radius;  // sparse-lowrank's taper radius ("" otherwise)
  int repeat = 0;
  std::string values;  // the worker's line
  long peak_rss_kib = 0;
};

// One configuration, run by the worker in its own process (process.hpp), so
// that the peak resident set is that configuration's alone.
Row run_configuration(const std::vector<std::string>& common, const std::string& solver, const std::string& centre,
                      long rank, int repeat, const std::string& radius = "") {
  std::vector<std::string> args = {"rank-study-run"};
  args.insert(args.end(), common.begin(), common.end());
  if (!radius.empty()) args.insert(args.end(), {"--taper-radius", radius});
  args.insert(args.end(), {"--solver", solver, "--centre", centre, "--rank", std::to_string(rank), "--repeat",
                           std::to_string(repeat)});
  WorkerResult w = run_self(args, "configuration " + solver + "/" + centre + " rank " + std::to_string(rank));
  Row row{solver, centre, rank, radius, repeat, std::move(w.output), w.peak_rss_kib};
  std::printf("%-8s %-9s rank %6ld%s repeat %d: %s, peak %ld KiB\n", row.solver.c_str(), row.centres.c_str(), row.rank,
              row.radius.empty() ? "" : (" r " + row.radius).c_str(), row.repeat, row.values.c_str(), row.peak_rss_kib);
  std::fflush(stdout);
  return row;
}

// "a,b,c" into its names, each checked by `check`.
template <class Check>
std::vector<std::string> split_names(const std::string& text, Check&& check) {
  std::vector<std::string> names;
  for (std::stringstream ss(text); ss.good();) {
    std::string s;
    std::getline(ss, s, ',');
    check(s);
    names.push_back(s);
  }
  return names;
}

// The study's axes, checked before any work.
struct StudyPlan {
  std::vector<int> ranks;
  std::vector<std::string> solvers, centres, radii;
};

StudyPlan check_study(const StudyArgs& a) {
  // Options the kernel or the solvers do not take are refused, as by fit.
  const bool mkl = parse_kernel_type(a.kernel) == KernelType::Mkl;
  if (!mkl && a.has_delta) throw InvalidArgument("--delta needs --kernel mkl");
  if (!mkl && a.has_sigma_rbfs) throw InvalidArgument("--sigma-rbfs needs --kernel mkl (pol, rbf and rbfs take --sigma)");
  require_positive("--sigma", a.sigma);
  require_positive("--sigma-rbfs", a.sigma_rbfs);
  require_in_range("--delta", a.delta, 0.0, 1.0);
  for (double l : parse_number_list("--lambda", a.lambda)) require_non_negative("--lambda", l);
  parse_pol_features(a.pol_features);
  if (a.repeats < 1) throw_invalid("--repeats", ">= 1", std::to_string(a.repeats));
  if (a.error_sample < 1) throw_invalid("--error-sample", ">= 1", std::to_string(a.error_sample));
  StudyPlan plan;
  plan.ranks = parse_int_list("--ranks", a.ranks);
  for (int r : plan.ranks) {
    if (r < 1) throw_invalid("--ranks", "ranks >= 1", std::to_string(r));
  }
  plan.solvers = split_names(a.solvers, [&](const std::string& s) {
    if (s != "nystrom" && s != "rff" && s != "sparse-lowrank") {
      throw_invalid("--solvers", "a list of nystrom, rff, sparse-lowrank", "'" + a.solvers + "'");
    }
  });
  plan.centres = split_names(a.centres, [](const std::string& s) { parse_centre_selection(s); });
  if (std::find(plan.solvers.begin(), plan.solvers.end(), "sparse-lowrank") != plan.solvers.end()) {
    if (a.taper_radius.empty()) throw InvalidArgument("--solvers sparse-lowrank needs --taper-radius r (or a list a,b,...)");
    for (double r : parse_number_list("--taper-radius", a.taper_radius)) {
      require_positive("--taper-radius", r);
      plan.radii.push_back(format_value(r));
    }
  } else if (!a.taper_radius.empty()) {
    throw InvalidArgument("--taper-radius needs sparse-lowrank in --solvers");
  }
  if (a.taper_smoothness < 0 || a.taper_smoothness > 2) {
    throw_invalid("--taper-smoothness", "0, 1 or 2", std::to_string(a.taper_smoothness));
  }
  return plan;
}

// The options every worker gets (the kernel, data and seeds of the study).
std::vector<std::string> worker_options(const StudyArgs& a) {
  std::vector<std::string> common = {"--data", a.data, "--test", a.test, "--kernel", a.kernel,
                                     "--sigma", format_value(a.sigma), "--sigma-rbfs", format_value(a.sigma_rbfs),
                                     "--delta", format_value(a.delta), "--lambda", a.lambda,
                                     "--threads", std::to_string(a.threads), "--seed", std::to_string(a.seed),
                                     "--error-sample", std::to_string(a.error_sample),
                                     "--pol-features", a.pol_features,
                                     "--taper-smoothness", std::to_string(a.taper_smoothness)};
  if (!a.ignore_q.empty()) common.insert(common.end(), {"--ignore-q", a.ignore_q});
  if (a.scale_inputs) common.push_back("--scale-inputs");
  if (a.standardize_targets) common.push_back("--standardize-targets");
  return common;
}

void write_study_csv(const std::vector<Row>& rows, const std::string& path) {
  AtomicOutputFile file(path);
  file.stream() << "solver,centres,rank,repeat,test_rms,kernel_rel_error,fit_seconds,predict_us_per_sample,peak_rss_kib,"
                   "taper_radius\n";
  for (const Row& r : rows) {
    file.stream() << r.solver << ',' << r.centres << ',' << r.rank << ',' << r.repeat << ',' << r.values << ','
                  << r.peak_rss_kib << ',' << r.radius << '\n';
  }
  file.commit();
}

// One configuration of the study.
struct StudyConfig {
  std::string solver, centres;
  long rank;
  int repeat;
  std::string radius;
};

// The configurations in one fixed order (n: the training set's size).
std::vector<StudyConfig> study_configs(const StudyArgs& a, const StudyPlan& plan, Index n) {
  std::vector<StudyConfig> configs;
  if (n <= a.exact_max) configs.push_back({"exact", "none", static_cast<long>(n), 0, ""});
  for (const std::string& solver : plan.solvers) {
    const std::vector<std::string> cs = solver == "rff" ? std::vector<std::string>{"none"} : plan.centres;
    const std::vector<std::string> rs = solver == "sparse-lowrank" ? plan.radii : std::vector<std::string>{""};
    for (const std::string& c : cs) {
      for (const std::string& radius : rs) {
        for (int rank : plan.ranks) {
          for (int rep = 0; rep < a.repeats; ++rep) {
            long rk = rank;
            if (solver == "rff" && rk % 2 != 0) ++rk;  // cos/sin pairs
            configs.push_back({solver, c, rk, rep, radius});
          }
        }
      }
    }
  }
  return configs;
}

// Runs the configurations: under mpirun configuration u on rank u mod P
// (each in its own child process, as always), the rows gathered in the
// configurations' order — the same rows as one process. Collective.
std::vector<Row> run_configurations(const distributed::Communicator& world, const std::vector<std::string>& common,
                                    const std::vector<StudyConfig>& configs) {
  const auto P = static_cast<std::size_t>(world.size());
  std::vector<Row> rows(configs.size());
  world.run([&] {
    for (std::size_t u = static_cast<std::size_t>(world.rank()); u < configs.size(); u += P) {
      const StudyConfig& c = configs[u];
      rows[u] = run_configuration(common, c.solver, c.centres, c.rank, c.repeat, c.radius);
    }
  });
  if (P == 1) return rows;
  std::string mine;  // each row from the rank that ran it: its values and peak, one line each
  for (std::size_t u = static_cast<std::size_t>(world.rank()); u < rows.size(); u += P) {
    mine += rows[u].values + "\n" + std::to_string(rows[u].peak_rss_kib) + "\n";
  }
  const std::vector<std::string> all = world.gather(mine);
  for (std::size_t q = 0; q < P; ++q) {
    std::istringstream in(all[q]);
    for (std::size_t u = q; u < rows.size(); u += P) {
      const StudyConfig& c = configs[u];
      std::string values, peak;
      std::getline(in, values);
      std::getline(in, peak);
      rows[u] = Row{c.solver, c.centres, c.rank, c.radius, c.repeat, values, std::stol(peak)};
    }
  }
  return rows;
}

// Under mpirun the configurations are dealt to the ranks (docs/distributed.md);
// rank 0 writes the table and the plot.
void run_study(const StudyArgs& a) {
  const distributed::Communicator& world = distributed::world();
  const std::string csv = (std::filesystem::path(a.out) / "rank_study.csv").string();
  const std::string png = (std::filesystem::path(a.out) / "rank_study.png").string();
  StudyPlan plan;
  Index n = 0;
  world.run([&] {  // every rank checks (the same files: the outcome agreed)
    plan = check_study(a);
    // The files: none of the outputs may be an input; the test set is read
    // here too, so that a bad one is reported once, not by every worker.
    std::error_code ec;
    if (std::filesystem::exists(a.out, ec) && !std::filesystem::is_directory(a.out, ec)) {
      throw IoError("--out: cannot write into '" + a.out + "': it is not a directory");
    }
    CommandFiles files;
    files.input("--data", a.data).input("--test", a.test);
    if (std::filesystem::is_directory(a.out, ec)) files.output("--out", csv).output("--out", png);
    files.check();
    const Dataset train = read_dataset_csv(a.data, TauColumns::Required);
    const Dataset test = read_dataset_csv(a.test, TauColumns::Required);
    if (test.dof != train.dof) {
      throw DataError(a.test + ": N = " + std::to_string(test.dof) + " joints, but --data " + a.data + " has N = " +
                      std::to_string(train.dof));
    }
    if (world.rank() == 0) std::filesystem::create_directories(a.out);
    for (int r : plan.ranks) {
      if (r > train.size()) {
        throw_invalid("--ranks", "ranks <= n = " + std::to_string(train.size()), std::to_string(r));
      }
    }
    n = train.size();
  });
  const std::vector<Row> rows = run_configurations(world, worker_options(a), study_configs(a, plan, n));
  if (world.rank() != 0) return;
  write_study_csv(rows, csv);
  std::printf("rank study written to %s\n", csv.c_str());
  if (!a.no_plots && run_plot("rank-study", embedded::plot_rank_study, {csv, png}, png, a.python)) {
    std::printf("plot written to %s\n", png.c_str());
  }
}

}  // namespace

void add_rank_study_command(CLI::App& app) {
  auto args = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "rank-study", "Accuracy, kernel error, time and memory of the Nystrom, random-feature and sparse + low-rank solvers against rank");
  add_kernel_options(cmd, *args);
  cmd->add_option("--ranks", args->ranks, "ranks to study, e.g. 50,100,200 (rff: feature counts)")->required();
  cmd->add_option("--solvers", args->solvers, "comma list of nystrom, rff, sparse-lowrank")->capture_default_str();
  cmd->add_option("--taper-radius", args->taper_radius, "sparse-lowrank: taper radius, or a list a,b,... (one configuration each)");
  cmd->add_option("--centres", args->centres, "comma list of uniform, leverage, pivoted (nystrom, sparse-lowrank)")
      ->capture_default_str();
  cmd->add_option("--repeats", args->repeats, "repeats per configuration (seeds seed .. seed + r - 1)")
      ->capture_default_str();
  cmd->add_option("--exact-max", args->exact_max, "add the exact solver as a reference row when n <= this")
      ->capture_default_str();
  cmd->add_option("--python", args->python, "python interpreter with matplotlib for the plot")->capture_default_str();
  cmd->add_flag("--no-plots", args->no_plots, "skip the PNG plot (no Python needed)");
  cmd->add_option("--out", args->out, "output directory (rank_study.csv, rank_study.png)")->required();
  cmd->callback([args, cmd] {
    args->has_delta = cmd->get_option("--delta")->count() > 0;
    args->has_sigma_rbfs = cmd->get_option("--sigma-rbfs")->count() > 0;
    run_study(*args);
  });

  // The per-configuration worker the study runs as a child process (hidden).
  auto wargs = std::make_shared<StudyArgs>();
  CLI::App* worker = app.add_subcommand("rank-study-run", "one rank-study configuration (internal)");
  worker->group("");
  add_kernel_options(worker, *wargs);
  worker->add_option("--solver", wargs->solver)->required();
  worker->add_option("--centre", wargs->centre)->required();
  worker->add_option("--rank", wargs->rank)->required();
  worker->add_option("--repeat", wargs->repeat)->required();
  worker->add_option("--taper-radius", wargs->taper_radius);
  worker->callback([wargs] { run_worker(*wargs); });
}

}  // namespace dynkern::cli
