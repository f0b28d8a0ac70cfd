// dynkern experiment: the paper's simulation study (SPEC §5), written to a directory.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "common.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/experiment/experiment.hpp"
#include "embedded_plot_experiment.hpp"
#include "progress.hpp"
#include "python.hpp"

namespace dynkern::cli {

namespace {

struct ExperimentArgs {
  std::string preset = "quick";
  std::string dof, conditions, kernels, variants;
  int robots = 0;
  long train = 0, test = 0;
  int threads = 0;
  std::uint64_t seed = 0;
  bool has_seed = false;
  std::string out;
  bool no_plots = false;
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
  if (a.robots != 0) c.robots = a.robots;
  if (a.train != 0) c.train = a.train;
  if (a.test != 0) c.test = a.test;
  if (a.has_seed) c.seed = a.seed;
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
  apply_threads(a.threads);
  // Under mpirun the (N, robot) groups are dealt to the ranks; rank 0 shows
  // its own progress, writes the files and plots (docs/distributed.md).
  const distributed::Communicator& world = distributed::world();
  Stopwatch clock;
  Progress progress("experiment");
  ExperimentProgress report;
  if (world.rank() == 0) report = [&](int done, int total, const std::string& what) { progress.update(done, total, what); };
  const auto rows = run_experiment(world, c, a.out, report);
  if (world.rank() == 0) progress.finish();
  if (!a.no_plots && world.rank() == 0) run_python(embedded::plot_experiment, {a.out}, "plotting");
  std::printf("experiment: %zu result rows in %.1f s\n", rows.size(), clock.seconds());
  std::printf("tables: %s/summary.md (per-robot rows: %s/results.csv, aggregates: %s/summary.csv)\n", a.out.c_str(),
              a.out.c_str(), a.out.c_str());
  if (!a.no_plots) std::printf("plots:  %s/fig1_ideal.png, %s/fig2_friction_noise.png\n", a.out.c_str(), a.out.c_str());
}

}  // namespace

void add_experiment_command(CLI::App& app) {
  auto args = std::make_shared<ExperimentArgs>();
  CLI::App* cmd = app.add_subcommand("experiment", "Run the paper's simulation study (SPEC 5) into a directory");
  cmd->add_option("--preset", args->preset, "quick (N=1..5, 3 robots, 2000/2000) | paper (N=1..7, 5 robots, 5000/5000)")
      ->capture_default_str();
  cmd->add_option("--dof", args->dof, "DOFs, a range lo-hi or a list (overrides the preset)");
  cmd->add_option("--robots", args->robots, "random robots per DOF (overrides the preset)");
  cmd->add_option("--train", args->train, "training samples per robot (overrides the preset)");
  cmd->add_option("--test", args->test, "test samples per robot (overrides the preset)");
  cmd->add_option("--conditions", args->conditions, "ideal,friction-noise (default both)");
  cmd->add_option("--kernels", args->kernels, "pol,rbf,rbfs,mkl (default all)");
  cmd->add_option("--variants", args->variants, "paper,invariant (default both; invariant: the kernels ignoring q1)");
  cmd->add_option("--threads", args->threads, "threads (0 = all cores)")->capture_default_str();
  auto* seed = cmd->add_option("--seed", args->seed, "seed of robots, states, noise and folds (default 1)");
  cmd->add_option("--out", args->out, "output directory (resumed when it holds an interrupted run)")->required();
  cmd->add_flag("--no-plots", args->no_plots, "skip the PNG plots (no Python needed)");
  cmd->callback([args, seed] {
    args->has_seed = seed->count() > 0;
    run_experiment_command(*args);
  });
}

}  // namespace dynkern::cli
