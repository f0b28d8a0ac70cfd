// dynkern predict: torques of a fitted model on a data-set CSV.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/metrics.hpp"
#include "dynkern/distributed/data.hpp"
#include "dynkern/distributed/metrics.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/io/duplicates.hpp"
#include "dynkern/model/model_io.hpp"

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

void print_errors(const ErrorSummary& e, int dof) {
  std::printf("%-6s %14s %14s %14s\n", "joint", "rms", "pe", "nmse");
  for (int j = 0; j < dof; ++j) {
    std::printf("%-6s %14.6e %14.6e %14.6e\n", ("tau" + std::to_string(j + 1)).c_str(), e.rms[j], e.peak[j], e.nmse[j]);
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

// Under mpirun every rank predicts its own rows of --data; rank 0 prints and
// writes the metrics, the predictions file is written by all (each its rows).
void run_predict(const PredictArgs& a) {
  apply_threads(a.threads);
  const distributed::Communicator& world = distributed::world();
  std::optional<Model> loaded;
  world.run([&] { loaded = load_model(a.model); });  // every rank reads the model
  const Model& model = *loaded;
  const distributed::LocalDataset local = distributed::read_dataset(world, a.data, TauColumns::Optional);
  const Dataset& data = local.data;
  const long total = static_cast<long>(local.rows.total);
  Matrix predicted;
  Stopwatch clock;
  world.run([&] {
    if (data.dof != model.dof) {
      throw DataError(a.data + ": N = " + std::to_string(data.dof) + " joints, but the model " + a.model +
                      " has N = " + std::to_string(model.dof));
    }
    predicted = model.predict(data.X);
  });
  double seconds = clock.seconds();
  world.max(&seconds, 1);  // the slowest rank's
  std::vector<std::string> header;
  for (int j = 1; j <= model.dof; ++j) header.push_back("tau" + std::to_string(j));
  distributed::write_csv(world, a.out, header, predicted);
  std::printf("predict: %ld samples, N = %d, %.3f s (%.2f us per sample); predictions written to %s\n", total,
              model.dof, seconds, 1e6 * seconds / static_cast<double>(total), a.out.c_str());
  world.run([&] {
    if ((!a.exclude_rows_of.empty() || !a.metrics_out.empty()) && !data.has_tau()) {
      throw InvalidArgument("--exclude-rows-of and --metrics-out need torque columns in " + a.data);
    }
  });
  if (!data.has_tau()) return;
  std::string csv = "subset,joint,n,mse,nmse,rms,pe\n";
  const ErrorSummary e = distributed::prediction_errors(world, predicted, data.tau);
  print_errors(e, model.dof);
  append_metrics(csv, "all", total, e);
  if (!a.exclude_rows_of.empty()) {
    // Every rank reads the whole reference set and looks up its own rows.
    std::vector<Index> keep;
    world.run([&] {
      const Dataset other = read_dataset_csv(a.exclude_rows_of, TauColumns::Required);
      const std::vector<bool> found = rows_found_in(data, other);
      for (Index i = 0; i < data.size(); ++i) {
        if (!found[static_cast<std::size_t>(i)]) keep.push_back(i);
      }
    });
    std::int64_t kept = static_cast<std::int64_t>(keep.size());
    world.sum(&kept, 1);
    std::printf("rows not in %s: %ld of %ld (%ld rows are exact duplicates)\n", a.exclude_rows_of.c_str(),
                static_cast<long>(kept), total, total - static_cast<long>(kept));
    if (kept == 0) {
      std::printf("(no rows left: no errors to report)\n");
    } else {
      const ErrorSummary u =
          distributed::prediction_errors(world, predicted(keep, Eigen::all), data.tau(keep, Eigen::all));
      print_errors(u, model.dof);
      append_metrics(csv, "not-in-reference", static_cast<long>(kept), u);
    }
  }
  if (!a.metrics_out.empty()) {
    world.run([&] {
      if (world.rank() != 0) return;
      AtomicOutputFile file(a.metrics_out);
      file.stream() << csv;
      file.commit();
    });
  }
}

}  // namespace

void add_predict_command(CLI::App& app) {
  auto args = std::make_shared<PredictArgs>();
  CLI::App* cmd = app.add_subcommand("predict", "Predict joint torques with a fitted model");
  cmd->add_option("--model", args->model, "model file written by dynkern fit")->required();
  cmd->add_option("--data", args->data,
                  "CSV with q1..qN, qd1..qdN, qdd1..qddN (tau1..tauN optional: errors are printed), or HDF5 (.h5: "
                  "datasets q, qd, qdd[, tau])")
      ->required();
  cmd->add_option("--out", args->out, "output CSV of predicted tau1..tauN")->required();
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
