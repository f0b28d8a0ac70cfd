// dynkern experiment: the paper's simulation study (SPEC §5), written to a directory.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "commands.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "common.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/resources.hpp"
#include "dynkern/experiment/experiment.hpp"
#include "embedded_plot_experiment.hpp"
#include "progress.hpp"
#include "process.hpp"

namespace dynkern::cli {

namespace {

struct ExperimentArgs {
  std::string preset = "quick";
  std::string dof, conditions, kernels, variants;
  int robots = 0;
  long train = 0, test = 0;
  int threads = 0;
  std::uint64_t seed = 0;
  std::string out;
  bool no_plots = false;
  std::string python = default_python();
  // Which options were given (0 is a value to refuse, not "not given").
  CLI::Option *robots_opt = nullptr, *train_opt = nullptr, *test_opt = nullptr, *seed_opt = nullptr;
};

// "1-7" or "1,3,5".
std::vector<int> parse_dofs(const std::string& text) {
  const auto dash = text.find('-');
  if (dash != std::string::npos) {
    const auto ends = parse_int_list("--dof", text.substr(0, dash) + "," + text.substr(dash + 1));
    if (ends[0] < 1 || ends[1] < ends[0]) throw_invalid("--dof", "a range lo-hi with 1 <= lo <= hi", "'" + text + "'");
    std::vector<int> v;
    for (int d = ends[0]; d <= ends[1]; ++d) v.push_back(d);
    return v;
  }
  return parse_int_list("--dof", text);
}

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> v;
  std::size_t pos = 0;
  while (true) {
    const auto comma = text.find(',', pos);
    v.push_back(text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return v;
}

void run_experiment_command(const ExperimentArgs& a) {
  ExperimentConfig c = ExperimentConfig::preset(a.preset);
  if (!a.dof.empty()) c.dofs = parse_dofs(a.dof);
  // A value given is used as given: 0 is refused, never read as "the preset's".
  if (a.robots_opt->count() > 0 && a.robots < 1) throw_invalid("--robots", "an integer >= 1", std::to_string(a.robots));
  if (a.train_opt->count() > 0 && a.train < c.folds) {
    throw_invalid("--train", "an integer >= the number of folds (" + std::to_string(c.folds) + ")", std::to_string(a.train));
  }
  if (a.test_opt->count() > 0 && a.test < 1) throw_invalid("--test", "an integer >= 1", std::to_string(a.test));
  if (a.robots_opt->count() > 0) c.robots = a.robots;
  if (a.train_opt->count() > 0) c.train = a.train;
  if (a.test_opt->count() > 0) c.test = a.test;
  if (a.seed_opt->count() > 0) c.seed = a.seed;
  if (!a.conditions.empty()) {
    c.conditions.clear();
    for (const auto& n : split_names(a.conditions)) c.conditions.push_back(parse_condition(n));
  }
  if (!a.kernels.empty()) {
    c.kernels.clear();
    for (const auto& n : split_names(a.kernels)) c.kernels.push_back(parse_kernel_type(n));
  }
  if (!a.variants.empty()) {
    c.variants.clear();
    for (const auto& n : split_names(a.variants)) c.variants.push_back(parse_variant(n));
  }
  c.validate();
  // Under mpirun the (N, robot) groups are dealt to the ranks; rank 0 shows
  // its own progress, writes the files and plots (docs/distributed.md).
  const distributed::Communicator& world = distributed::world();
  world.run([&] {  // every rank's node checked, the outcome agreed
    std::error_code ec;
    if (std::filesystem::exists(a.out, ec) && !std::filesystem::is_directory(a.out, ec)) {
      throw IoError("--out: cannot write into '" + a.out + "': it is not a directory");
    }
    // The largest allocations, before any robot is simulated: the n x n kernel
    // matrix of the cross-validation and the simulated sets (5N columns per sample).
    const double n = static_cast<double>(c.train);
    const double N = static_cast<double>(*std::max_element(c.dofs.begin(), c.dofs.end()));
    require_memory("experiment --train " + std::to_string(c.train) + " (the n x n kernel matrix of the cross-validation)",
                   8.0 * n * n + 8.0 * 5.0 * N * (n + static_cast<double>(c.test)));
  });
  apply_threads(a.threads);
  Stopwatch clock;
  Progress progress("experiment");
  ExperimentProgress report;
  if (world.rank() == 0) report = [&](int done, int total, const std::string& what) { progress.update(done, total, what); };
  const auto rows = run_experiment(world, c, a.out, report);
  if (world.rank() == 0) progress.finish();
  const bool plotted = !a.no_plots && world.rank() == 0 &&
                       run_plot("experiment", embedded::plot_experiment, {a.out},
                                a.out + "/fig1_ideal.png, fig2_friction_noise.png", a.python);
  std::printf("experiment: %zu result rows in %.1f s\n", rows.size(), clock.seconds());
  std::printf("tables: %s/summary.md (per-robot rows: %s/results.csv, aggregates: %s/summary.csv)\n", a.out.c_str(),
              a.out.c_str(), a.out.c_str());
  if (plotted) std::printf("plots:  %s/fig1_ideal.png, %s/fig2_friction_noise.png\n", a.out.c_str(), a.out.c_str());
}

}  // namespace

void add_experiment_command(CLI::App& app) {
  auto args = std::make_shared<ExperimentArgs>();
  CLI::App* cmd = app.add_subcommand("experiment", "Run the paper's simulation study (SPEC 5) into a directory");
  cmd->add_option("--preset", args->preset, "quick (N=1..5, 3 robots, 2000/2000) | paper (N=1..7, 5 robots, 5000/5000)")
      ->capture_default_str();
  cmd->add_option("--dof", args->dof, "DOFs, a range lo-hi or a list (overrides the preset)");
  args->robots_opt = cmd->add_option("--robots", args->robots, "random robots per DOF (overrides the preset)");
  args->train_opt = cmd->add_option("--train", args->train, "training samples per robot (overrides the preset)");
  args->test_opt = cmd->add_option("--test", args->test, "test samples per robot (overrides the preset)");
  cmd->add_option("--conditions", args->conditions, "ideal,friction-noise (default both)");
  cmd->add_option("--kernels", args->kernels, "pol,rbf,rbfs,mkl (default all)");
  cmd->add_option("--variants", args->variants, "paper,invariant (default both; invariant: the kernels ignoring q1)");
  cmd->add_option("--threads", args->threads, "threads (0 = all cores)")->capture_default_str();
  args->seed_opt = cmd->add_option("--seed", args->seed, "seed of robots, states, noise and folds (default 1)");
  cmd->add_option("--out", args->out, "output directory (resumed when it holds an interrupted run)")->required();
  cmd->add_flag("--no-plots", args->no_plots, "skip the PNG plots (no Python needed)");
  cmd->add_option("--python", args->python, "python interpreter with matplotlib for the plots")->capture_default_str();
  cmd->callback([args] { run_experiment_command(*args); });
}

}  // namespace dynkern::cli
