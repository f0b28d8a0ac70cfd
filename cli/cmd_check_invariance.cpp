// dynkern check-invariance: does ignoring a joint's angle cost accuracy on these data?
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "files.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/selection/invariance.hpp"

namespace dynkern::cli {

namespace {

struct CheckArgs {
  std::string data;
  InvarianceOptions options;
  std::string kernel = "rbfs";
  bool raw = false;
  int threads = 0;
};

// "+12.3%", or why there is no relative change: both RMS 0 (an all-zero
// joint, fitted exactly) or only the reference 0.
std::string change_text(double ignoring, double using_q) {
  if (using_q == 0.0) return ignoring == 0.0 ? "n/a (both 0)" : "n/a (0 using q)";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%+9.1f%%", 100.0 * (ignoring / using_q - 1.0));
  return buffer;
}

void run_check(CheckArgs a) {
  a.options.kernel = parse_kernel_type(a.kernel);
  a.options.scale_inputs = a.options.standardize_targets = !a.raw;
  CommandFiles().input("--data", a.data).check();
  apply_threads(a.threads);
  const Dataset data = read_dataset_csv(a.data, TauColumns::Required);
  a.options.validate(data.dof);
  Stopwatch clock;
  const InvarianceReport r = check_invariance(data, a.options);
  std::vector<std::string> joints;
  for (int k = 1; k <= data.dof; ++k) joints.push_back("tau" + std::to_string(k));
  const char* overflow = "the torques or the inputs are too large in magnitude for the fit";
  require_finite(Matrix(r.rms_using.transpose()), joints, "the held-out RMS values using q", overflow);
  require_finite(Matrix(r.rms_ignoring.transpose()), joints, "the held-out RMS values ignoring q", overflow);
  const int j = a.options.joint;
  std::printf("check-invariance: joint %d, kernel %s, %ld samples fitted (%d-fold CV), %ld held out; %.1f s\n", j,
              a.kernel.c_str(), static_cast<long>(r.fit_samples), a.options.folds, static_cast<long>(r.check_samples),
              clock.seconds());
  std::printf("%-6s %16s %16s %10s\n", "joint", ("rms_using_q" + std::to_string(j)).c_str(),
              ("rms_ignoring_q" + std::to_string(j)).c_str(), "change");
  for (int k = 0; k < data.dof; ++k) {
    std::printf("%-6s %16.6e %16.6e %10s\n", ("tau" + std::to_string(k + 1)).c_str(), r.rms_using[k],
                r.rms_ignoring[k], change_text(r.rms_ignoring[k], r.rms_using[k]).c_str());
  }
  std::printf("%-6s %16.6e %16.6e %10s\n", "all", r.rms_using_all, r.rms_ignoring_all,
              change_text(r.rms_ignoring_all, r.rms_using_all).c_str());
  if (r.invariant) {
    std::printf("verdict: ignoring q%d costs no accuracy (no joint's held-out RMS grows by more than %.0f%%): "
                "the torques look invariant to q%d; --ignore-q %d is safe here\n",
                j, 100 * a.options.tolerance, j, j);
  } else {
    std::printf("verdict: ignoring q%d costs accuracy (some joint's held-out RMS grows by more than %.0f%%): "
                "the torques depend on q%d; keep it\n",
                j, 100 * a.options.tolerance, j);
  }
}

}  // namespace

void add_check_invariance_command(CLI::App& app) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = app.add_subcommand("check-invariance",
                                     "Test on data whether the torques depend on a joint's angle (fit with and without it)");
  cmd->add_option("--data", args->data, "CSV with q, qd, qdd and tau columns")->required();
  cmd->add_option("--joint", args->options.joint, "the 1-based joint whose angle is tested")->required();
  cmd->add_option("--kernel", args->kernel, "pol | rbf | rbfs | mkl")->capture_default_str();
  cmd->add_option("--cv", args->options.folds, "cross-validation folds")->capture_default_str();
  cmd->add_option("--check-fraction", args->options.check_fraction, "share of samples held out for the comparison")
      ->capture_default_str();
  cmd->add_option("--tolerance", args->options.tolerance, "largest accepted relative RMS increase")->capture_default_str();
  cmd->add_option("--seed", args->options.seed, "seed of the split and the folds")->capture_default_str();
  cmd->add_flag("--raw", args->raw, "no input scaling or target standardisation (default: both on)");
  cmd->add_option("--threads", args->threads, "threads (0 = all cores)")->capture_default_str();
  cmd->callback([args] { run_check(*args); });
}

}  // namespace dynkern::cli
