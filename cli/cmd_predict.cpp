// dynkern predict: torques of a fitted model on a data-set CSV.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/metrics.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/model_io.hpp"

namespace dynkern::cli {

namespace {

struct PredictArgs {
  std::string model;
  std::string data;
  std::string out;
  int threads = 0;
};

void run_predict(const PredictArgs& a) {
  apply_threads(a.threads);
  const Model model = load_model(a.model);
  const Dataset data = read_dataset_csv(a.data, TauColumns::Optional);
  if (data.dof != model.dof) {
    throw DataError(a.data + ": N = " + std::to_string(data.dof) + " joints, but the model " + a.model + " has N = " +
                    std::to_string(model.dof));
  }
  Stopwatch clock;
  const Matrix predicted = model.predict(data.X);
  const double seconds = clock.seconds();
  std::vector<std::string> header;
  for (int j = 1; j <= model.dof; ++j) header.push_back("tau" + std::to_string(j));
  write_csv(a.out, header, predicted);
  std::printf("predict: %ld samples, N = %d, %.3f s (%.2f us per sample); predictions written to %s\n",
              static_cast<long>(data.size()), model.dof, seconds, 1e6 * seconds / static_cast<double>(data.size()),
              a.out.c_str());
  if (data.has_tau()) {
    const ErrorSummary e = prediction_errors(predicted, data.tau);
    std::printf("%-6s %14s %14s\n", "joint", "rms", "pe");
    for (int j = 0; j < model.dof; ++j) {
      std::printf("%-6s %14.6e %14.6e\n", ("tau" + std::to_string(j + 1)).c_str(), e.rms[j], e.peak[j]);
    }
    std::printf("%-6s %14.6e %14.6e\n", "all", e.rms_all, e.peak_all);
  }
}

}  // namespace

void add_predict_command(CLI::App& app) {
  auto args = std::make_shared<PredictArgs>();
  CLI::App* cmd = app.add_subcommand("predict", "Predict joint torques with a fitted model");
  cmd->add_option("--model", args->model, "model file written by dynkern fit")->required();
  cmd->add_option("--data", args->data, "CSV with q1..qN, qd1..qdN, qdd1..qddN (tau1..tauN optional: errors are printed)")
      ->required();
  cmd->add_option("--out", args->out, "output CSV of predicted tau1..tauN")->required();
  cmd->add_option("--threads", args->threads, "threads (0 = all cores)")->capture_default_str();
  cmd->callback([args] { run_predict(*args); });
}

}  // namespace dynkern::cli
