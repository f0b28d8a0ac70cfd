// dynkern predict: torques of a fitted model on a data-set CSV.
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/metrics.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/io/duplicates.hpp"
#include "dynkern/model/model_io.hpp"
#include "layout.hpp"

namespace dynkern::cli {

namespace {

struct PredictArgs {
  std::string model;
  std::string data;
  std::string out;
  std::string exclude_rows_of;
  std::string metrics_out;
  int threads = 0;
};

void print_errors(const ErrorSummary& e, int dof, bool general) {
  std::printf("%-6s %14s %14s %14s\n", "joint", "rms", "pe", "nmse");
  for (int j = 0; j < dof; ++j) {
    std::printf("%-6s %14.6e %14.6e %14.6e\n", output_column(general, j).c_str(), e.rms[j], e.peak[j], e.nmse[j]);
  }
  std::printf("%-6s %14.6e %14.6e %14.6e\n", "all", e.rms_all, e.peak_all, e.nmse_mean);
}

// One row per joint and one "mean" row (rms over all, peak over all, mean nMSE).
void append_metrics(std::string& csv, const std::string& subset, long n, const ErrorSummary& e) {
  char line[256];
  for (Index j = 0; j < e.mse.size(); ++j) {
    std::snprintf(line, sizeof line, "%s,%ld,%ld,%.17g,%.17g,%.17g,%.17g\n", subset.c_str(), static_cast<long>(j + 1), n,
                  e.mse[j], e.nmse[j], e.rms[j], e.peak[j]);
    csv += line;
  }
  std::snprintf(line, sizeof line, "%s,mean,%ld,%.17g,%.17g,%.17g,%.17g\n", subset.c_str(), n, e.mse.mean(), e.nmse_mean,
                e.rms_all, e.peak_all);
  csv += line;
}

void run_predict(const PredictArgs& a) {
  apply_threads(a.threads);
  const Model model = load_model(a.model);
  const Dataset data = read_dataset_csv(a.data, TauColumns::Optional);
  check_data_fits_model(model, data, a.data, a.model);
  Stopwatch clock;
  const Matrix predicted = model.predict(data.X);
  const double seconds = clock.seconds();
  write_csv(a.out, output_header(model), predicted);
  std::printf("predict: %ld samples, N = %d, %.3f s (%.2f us per sample); predictions written to %s\n",
              static_cast<long>(data.size()), model.dof, seconds, 1e6 * seconds / static_cast<double>(data.size()),
              a.out.c_str());
  if ((!a.exclude_rows_of.empty() || !a.metrics_out.empty()) && !data.has_tau()) {
    throw InvalidArgument("--exclude-rows-of and --metrics-out need torque columns in " + a.data);
  }
  if (data.has_tau()) {
    std::string csv = "subset,joint,n,mse,nmse,rms,pe\n";
    const ErrorSummary e = prediction_errors(predicted, data.tau);
    print_errors(e, model.dof, data.general());
    append_metrics(csv, "all", static_cast<long>(data.size()), e);
    if (!a.exclude_rows_of.empty()) {
      const Dataset other = read_dataset_csv(a.exclude_rows_of, TauColumns::Required);
      const std::vector<bool> found = rows_found_in(data, other);
      std::vector<Index> keep;
      for (Index i = 0; i < data.size(); ++i) {
        if (!found[static_cast<std::size_t>(i)]) keep.push_back(i);
      }
      std::printf("rows not in %s: %zu of %ld (%ld rows are exact duplicates)\n", a.exclude_rows_of.c_str(), keep.size(),
                  static_cast<long>(data.size()), static_cast<long>(data.size()) - static_cast<long>(keep.size()));
      if (keep.empty()) {
        std::printf("(no rows left: no errors to report)\n");
      } else {
        const ErrorSummary u = prediction_errors(predicted(keep, Eigen::all), data.tau(keep, Eigen::all));
        print_errors(u, model.dof, data.general());
        append_metrics(csv, "not-in-reference", static_cast<long>(keep.size()), u);
      }
    }
    if (!a.metrics_out.empty()) {
      AtomicOutputFile file(a.metrics_out);
      file.stream() << csv;
      file.commit();
    }
  }
}

}  // namespace

void add_predict_command(CLI::App& app) {
  auto args = std::make_shared<PredictArgs>();
  CLI::App* cmd = app.add_subcommand("predict", "Predict joint torques with a fitted model");
  cmd->add_option("--model", args->model, "model file written by dynkern fit")->required();
  cmd->add_option("--data", args->data, "CSV with q1..qN, qd1..qdN, qdd1..qddN (tau1..tauN optional: errors are printed); "
                  "for a model of general data x1..xd (y1..yk optional)")
      ->required();
  cmd->add_option("--out", args->out, "output CSV of predicted tau1..tauN (general data: y1..yk)")->required();
  cmd->add_option("--exclude-rows-of", args->exclude_rows_of,
                  "also report errors on the rows of --data that do not occur (inputs and torques identical) in this CSV, "
                  "e.g. the training set")
      ->check(CLI::ExistingFile);
  cmd->add_option("--metrics-out", args->metrics_out,
                  "write the errors as CSV: subset,joint,n,mse,nmse,rms,pe (nmse = mse / variance of the targets)");
  cmd->add_option("--threads", args->threads, "threads (0 = all cores)")->capture_default_str();
  cmd->callback([args] { run_predict(*args); });
}

}  // namespace dynkern::cli
