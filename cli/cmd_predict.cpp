// dynkern predict: torques of a fitted model on a data-set CSV.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "files.hpp"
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

void print_errors(std::FILE* report, const ErrorSummary& e, int dof, bool general) {
  std::fprintf(report, "%-6s %14s %14s %14s\n", "joint", "rms", "pe", "nmse");
  for (int j = 0; j < dof; ++j) {
    std::fprintf(report, "%-6s %14.6e %14.6e %14s\n", output_column(general, j).c_str(), e.rms[j], e.peak[j],
                 nmse_text(e.nmse[j]).c_str());
  }
  std::fprintf(report, "%-6s %14.6e %14.6e %14s\n", "all", e.rms_all, e.peak_all, nmse_text(e.nmse_mean).c_str());
}

// One row per joint and one "mean" row (rms over all, peak over all, mean nMSE);
// an undefined nMSE (constant target) is an empty field.
void append_metrics(std::string& csv, const std::string& subset, long n, const ErrorSummary& e) {
  auto nmse = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::isnan(v) ? std::string() : std::string(b);
  };
  char line[256];
  for (Index j = 0; j < e.mse.size(); ++j) {
    std::snprintf(line, sizeof line, "%s,%ld,%ld,%.17g,%s,%.17g,%.17g\n", subset.c_str(), static_cast<long>(j + 1), n,
                  e.mse[j], nmse(e.nmse[j]).c_str(), e.rms[j], e.peak[j]);
    csv += line;
  }
  std::snprintf(line, sizeof line, "%s,mean,%ld,%.17g,%s,%.17g,%.17g\n", subset.c_str(), n, e.mse.mean(),
                nmse(e.nmse_mean).c_str(), e.rms_all, e.peak_all);
  csv += line;
}

// The errors of one subset, checked finite before anything is printed or written.
ErrorSummary subset_errors(const Matrix& predicted, const Matrix& tau, bool metrics_file) {
  const ErrorSummary e = prediction_errors(predicted, tau);
  require_finite_errors(e, metrics_file);
  return e;
}

void run_predict(const PredictArgs& a) {
  // Every file checked, everything computed, then the outputs written together.
  const CommandFiles files = CommandFiles()
                                 .input("--model", a.model)
                                 .input("--data", a.data)
                                 .input("--exclude-rows-of", a.exclude_rows_of)
                                 .output("--out", a.out)
                                 .output("--metrics-out", a.metrics_out);
  files.check();
  std::FILE* report = files.writes_standard_output() ? stderr : stdout;
  apply_threads(a.threads);
  const Model model = load_model(a.model);
  const Dataset data = read_dataset_csv(a.data, TauColumns::Optional);
  check_data_fits_model(model, data, a.data, a.model);
  if ((!a.exclude_rows_of.empty() || !a.metrics_out.empty()) && !data.has_tau()) {
    throw InvalidArgument("--exclude-rows-of and --metrics-out need torque columns in " + a.data);
  }
  Dataset other;
  if (!a.exclude_rows_of.empty()) {
    other = read_dataset_csv(a.exclude_rows_of, TauColumns::Optional);
    if (!other.has_tau()) {
      throw DataError("--exclude-rows-of " + a.exclude_rows_of + ": no torque columns tau1..tau" +
                      std::to_string(other.dof) + " (rows are matched on their inputs and torques)");
    }
  }
  Stopwatch clock;
  const Matrix predicted = model.predict(data.X);
  const double seconds = clock.seconds();
  const std::vector<std::string> header = output_header(model);
  require_finite(predicted, header, "the predictions",
                 "the model overflows on these inputs (the magnitudes of the inputs or of the model's training "
                 "torques are too large)");

  std::optional<ErrorSummary> all, rest;
  std::vector<Index> keep;
  std::string csv = "subset,joint,n,mse,nmse,rms,pe\n";
  if (data.has_tau()) {
    all = subset_errors(predicted, data.tau, !a.metrics_out.empty());
    append_metrics(csv, "all", static_cast<long>(data.size()), *all);
    if (!a.exclude_rows_of.empty()) {
      const std::vector<bool> found = rows_found_in(data, other);
      for (Index i = 0; i < data.size(); ++i) {
        if (!found[static_cast<std::size_t>(i)]) keep.push_back(i);
      }
      if (!keep.empty()) {
        rest = subset_errors(predicted(keep, Eigen::all), data.tau(keep, Eigen::all), !a.metrics_out.empty());
        append_metrics(csv, "not-in-reference", static_cast<long>(keep.size()), *rest);
      }
    }
  }
  AtomicOutputFile out(a.out);
  write_csv(out.stream(), header, predicted);
  std::optional<AtomicOutputFile> metrics;
  if (!a.metrics_out.empty()) {
    metrics.emplace(a.metrics_out);
    metrics->stream() << csv;
  }
  commit_all({&out, metrics ? &*metrics : nullptr});

  std::fprintf(report, "predict: %ld samples, %s = %d, %.3f s (%.2f us per sample); predictions written to %s\n",
               static_cast<long>(data.size()), model.inputs > 0 ? "k" : "N", model.dof, seconds,
               1e6 * seconds / static_cast<double>(data.size()), a.out.c_str());
  if (all) print_errors(report, *all, model.dof, data.general());
  if (!a.exclude_rows_of.empty()) {
    std::fprintf(report, "rows not in %s: %zu of %ld (%ld rows are exact duplicates)\n", a.exclude_rows_of.c_str(),
                 keep.size(), static_cast<long>(data.size()), static_cast<long>(data.size()) - static_cast<long>(keep.size()));
    if (rest) {
      print_errors(report, *rest, model.dof, data.general());
    } else {
      std::fprintf(report, "(no rows left: no errors to report)\n");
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
  cmd->add_option("--out", args->out, "output CSV of predicted tau1..tauN (general data: y1..yk; '-': standard output; the report then goes to standard error)")->required();
  cmd->add_option("--exclude-rows-of", args->exclude_rows_of,
                  "also report errors on the rows of --data that do not occur (inputs and torques identical) in this CSV, "
                  "e.g. the training set");
  cmd->add_option("--metrics-out", args->metrics_out,
                  "write the errors as CSV: subset,joint,n,mse,nmse,rms,pe (nmse = mse / variance of the targets)");
  cmd->add_option("--threads", args->threads, "threads (0 = all cores)")->capture_default_str();
  cmd->callback([args] { run_predict(*args); });
}

}  // namespace dynkern::cli
