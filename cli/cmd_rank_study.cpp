// dynkern rank-study: accuracy, kernel approximation error, time and memory of
// the low-rank solvers against their rank, one child process per configuration.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "common.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/metrics.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/solvers/centres.hpp"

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
  std::string ranks;
  std::string solvers = "nystrom,rff";
  std::string centres = "uniform";
  int repeats = 1;
  long exact_max = 20000;
  std::string out;
  std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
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

// Runs the worker for one configuration in a child process and reads its
// peak resident set size from wait4's rusage.
Row run_child(const std::vector<std::string>& common, const std::string& solver,
              const std::string& centre, long rank, int repeat, const std::string& radius = "") {
  std::vector<std::string> args = {"dynkern", "rank-study-run"};
  args.insert(args.end(), common.begin(), common.end());
  if (!radius.empty()) args.insert(args.end(), {"--taper-radius", radius});
  for (const std::string& s : {std::string("--solver"), solver, std::string("--centre"), centre, std::string("--rank"),
                               std::to_string(rank), std::string("--repeat"), std::to_string(repeat)}) {
    args.push_back(s);
  }
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  // The worker runs as a process of its own, not as an MPI rank: without the
  // launcher's variables (built before fork: the child only calls execve).
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view v(*e);
    if (!v.starts_with("OMPI_") && !v.starts_with("PMIX_") && !v.starts_with("PMI_")) env.emplace_back(v);
  }
  std::vector<char*> envp;
  for (std::string& v : env) envp.push_back(v.data());
  envp.push_back(nullptr);
  int out_pipe[2];
  if (::pipe(out_pipe) != 0) throw IoError(std::string("pipe: ") + std::strerror(errno));
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid < 0) throw IoError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(out_pipe[1], STDOUT_FILENO);
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    ::execve("/proc/self/exe", argv.data(), envp.data());
    std::perror("dynkern rank-study: exec");
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  std::string text;
  char buffer[4096];
  for (;;) {
    const ssize_t got = ::read(out_pipe[0], buffer, sizeof buffer);
    if (got <= 0) break;
    text.append(buffer, static_cast<std::size_t>(got));
  }
  ::close(out_pipe[0]);
  int status = 0;
  struct rusage usage {};
  ::wait4(pid, &status, 0, &usage);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("configuration " + solver + "/" + centre + " rank " + std::to_string(rank) +
                             " failed (see the message above)");
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  Row row{solver, centre, rank, radius, repeat, text, usage.ru_maxrss};
  return row;
}

// Plots rank_study.csv with matplotlib (log–log, one line per solver/centres).
const char* kPlotScript = R"PY(
import csv, sys
from collections import defaultdict
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open(sys.argv[1])))
groups = defaultdict(lambda: defaultdict(list))
exact = None
for r in rows:
    if r["solver"] == "exact":
        exact = float(r["test_rms"])
        continue
    key = r["solver"] if r["centres"] == "none" else r["solver"] + " / " + r["centres"]
    if r.get("taper_radius"):
        key += " r=" + r["taper_radius"]
    groups[key][int(r["rank"])].append((float(r["test_rms"]), float(r["kernel_rel_error"])))
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
for key in sorted(groups):
    ranks = sorted(groups[key])
    for ax, k in zip(axes, (0, 1)):
        mean = [sum(v[k] for v in groups[key][m]) / len(groups[key][m]) for m in ranks]
        lo = [min(v[k] for v in groups[key][m]) for m in ranks]
        hi = [max(v[k] for v in groups[key][m]) for m in ranks]
        line, = ax.plot(ranks, mean, marker="o", label=key)
        ax.fill_between(ranks, lo, hi, color=line.get_color(), alpha=0.15)
if exact is not None:
    axes[0].axhline(exact, color="k", linestyle="--", label="exact KRR")
for ax, title in zip(axes, ("test RMS error", "kernel error ||K - K~||_F / ||K||_F")):
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("rank (centres m / features D)")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
axes[0].legend()
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
)PY";

bool plot(const std::string& python, const std::string& csv, const std::string& png) {
  const std::string tmp = png + ".tmp.png";
  const std::string command = "'" + python + "' - '" + csv + "' '" + tmp + "'";
  FILE* p = ::popen(command.c_str(), "w");
  if (p == nullptr) return false;
  std::fputs(kPlotScript, p);
  const int status = ::pclose(p);
  if (status != 0) {
    std::remove(tmp.c_str());
    return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, png, ec);
  return !ec;
}

void run_study(const StudyArgs& a) {
  // Check every parameter before any work.
  parse_kernel_type(a.kernel);
  require_positive("--sigma", a.sigma);
  require_positive("--sigma-rbfs", a.sigma_rbfs);
  require_in_range("--delta", a.delta, 0.0, 1.0);
  for (double l : parse_number_list("--lambda", a.lambda)) require_non_negative("--lambda", l);
  parse_pol_features(a.pol_features);
  if (a.repeats < 1) throw_invalid("--repeats", ">= 1", std::to_string(a.repeats));
  if (a.error_sample < 1) throw_invalid("--error-sample", ">= 1", std::to_string(a.error_sample));
  const std::vector<int> ranks = parse_int_list("--ranks", a.ranks);
  for (int r : ranks) {
    if (r < 1) throw_invalid("--ranks", "ranks >= 1", std::to_string(r));
  }
  std::vector<std::string> solvers, centres;
  for (std::stringstream ss(a.solvers); ss.good();) {
    std::string s;
    std::getline(ss, s, ',');
    if (s != "nystrom" && s != "rff" && s != "sparse-lowrank") {
      throw_invalid("--solvers", "a list of nystrom, rff, sparse-lowrank", "'" + a.solvers + "'");
    }
    solvers.push_back(s);
  }
  for (std::stringstream ss(a.centres); ss.good();) {
    std::string s;
    std::getline(ss, s, ',');
    parse_centre_selection(s);
    centres.push_back(s);
  }
  std::vector<std::string> radii;
  if (std::find(solvers.begin(), solvers.end(), "sparse-lowrank") != solvers.end()) {
    if (a.taper_radius.empty()) throw InvalidArgument("--solvers sparse-lowrank needs --taper-radius r (or a list a,b,...)");
    for (double r : parse_number_list("--taper-radius", a.taper_radius)) {
      require_positive("--taper-radius", r);
      radii.push_back(format_value(r));
    }
  }
  if (a.taper_smoothness < 0 || a.taper_smoothness > 2) {
    throw_invalid("--taper-smoothness", "0, 1 or 2", std::to_string(a.taper_smoothness));
  }
  if (distributed::world().rank() == 0) std::filesystem::create_directories(a.out);
  const Dataset train = read_dataset_csv(a.data, TauColumns::Required);  // (every rank: it checks the ranks)
  for (int r : ranks) {
    if (r > train.size()) {
      throw_invalid("--ranks", "ranks <= n = " + std::to_string(train.size()), std::to_string(r));
    }
  }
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

  // The configurations in one fixed order; under mpirun configuration u runs
  // on rank u mod P (each in its own child process, as always) and the rows
  // are gathered in that order: the same rows as one process.
  struct Config {
    std::string solver, centres;
    long rank;
    int repeat;
    std::string radius;
  };
  std::vector<Config> configs;
  if (train.size() <= a.exact_max) configs.push_back({"exact", "none", static_cast<long>(train.size()), 0, ""});
  for (const std::string& solver : solvers) {
    const std::vector<std::string> cs = solver == "rff" ? std::vector<std::string>{"none"} : centres;
    const std::vector<std::string> rs = solver == "sparse-lowrank" ? radii : std::vector<std::string>{""};
    for (const std::string& c : cs) {
      for (const std::string& radius : rs) {
        for (int rank : ranks) {
          for (int rep = 0; rep < a.repeats; ++rep) {
            long rk = rank;
            if (solver == "rff" && rk % 2 != 0) ++rk;  // cos/sin pairs
            configs.push_back({solver, c, rk, rep, radius});
          }
        }
      }
    }
  }
  const distributed::Communicator& world = distributed::world();
  std::vector<Row> rows(configs.size());
  world.run([&] {
    for (std::size_t u = 0; u < configs.size(); ++u) {
      if (static_cast<int>(u % static_cast<std::size_t>(world.size())) != world.rank()) continue;
      const Config& c = configs[u];
      rows[u] = run_child(common, c.solver, c.centres, c.rank, c.repeat, c.radius);
      const Row& r = rows[u];
      std::printf("%-8s %-9s rank %6ld%s repeat %d: %s, peak %ld KiB\n", r.solver.c_str(), r.centres.c_str(), r.rank,
                  r.radius.empty() ? "" : (" r " + r.radius).c_str(), r.repeat, r.values.c_str(), r.peak_rss_kib);
      std::fflush(stdout);
    }
  });
  if (world.size() > 1) {  // each row from the rank that ran it
    std::string mine;
    for (std::size_t u = world.rank(); u < rows.size(); u += static_cast<std::size_t>(world.size())) {
      mine += rows[u].values + "\n" + std::to_string(rows[u].peak_rss_kib) + "\n";
    }
    const std::vector<std::string> all = world.gather(mine);
    for (int q = 0; q < world.size(); ++q) {
      std::istringstream in(all[static_cast<std::size_t>(q)]);
      for (std::size_t u = static_cast<std::size_t>(q); u < rows.size(); u += static_cast<std::size_t>(world.size())) {
        const Config& c = configs[u];
        std::string values, peak;
        std::getline(in, values);
        std::getline(in, peak);
        rows[u] = Row{c.solver, c.centres, c.rank, c.radius, c.repeat, values, std::stol(peak)};
      }
    }
  }
  const std::string csv = (std::filesystem::path(a.out) / "rank_study.csv").string();
  if (world.rank() != 0) return;  // rank 0 writes the table and the plot
  {
    AtomicOutputFile file(csv);
    file.stream() << "solver,centres,rank,repeat,test_rms,kernel_rel_error,fit_seconds,predict_us_per_sample,peak_rss_kib,"
                     "taper_radius\n";
    for (const Row& r : rows) {
      file.stream() << r.solver << ',' << r.centres << ',' << r.rank << ',' << r.repeat << ',' << r.values << ','
                    << r.peak_rss_kib << ',' << r.radius << '\n';
    }
    file.commit();
  }
  const std::string png = (std::filesystem::path(a.out) / "rank_study.png").string();
  std::printf("rank study written to %s\n", csv.c_str());
  if (plot(a.python, csv, png)) {
    std::printf("plot written to %s\n", png.c_str());
  } else {
    std::fprintf(stderr, "dynkern rank-study: warning: %s not written (needs %s with matplotlib; --python)\n",
                 png.c_str(), a.python.c_str());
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
  cmd->add_option("--out", args->out, "output directory (rank_study.csv, rank_study.png)")->required();
  cmd->callback([args] { run_study(*args); });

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
