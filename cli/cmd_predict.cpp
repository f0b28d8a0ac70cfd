// dynkern predict: torques of a fitted model on a data-set CSV.
#include <cmath>
#include <cstdint>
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
#include "dynkern/distributed/data.hpp"
#include "dynkern/distributed/metrics.hpp"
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
  bool std = false;                  // --std given
  std::string std_kind;              // its value: "" (= predictive), "predictive" or "latent"
  double interval = 0.0;             // --interval P (0: none)
  bool has_interval = false;
};

// Φ⁻¹(p), the standard normal quantile: Acklam's rational approximation
// (relative error < 1.2e-9) refined by one Halley step on erfc (to rounding).
double normal_quantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00, 3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p <= 1.0 - 0.02425) {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log(1.0 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2.0 * M_PI) * std::exp(x * x / 2.0);
  return x - u / (1.0 + x * u / 2.0);
}

// The prediction CSV's columns: tau1..tauN (general data: y1..yk), then std1..stdN with --std, then
// lo1..loN, hi1..hiN with --interval (mean ∓ z·std, z = Φ⁻¹((1 + P)/2)).
Matrix prediction_table(const PredictArgs& a, const Model& model, const Matrix& mean, const Matrix* std,
                        std::vector<std::string>& header) {
  const int dof = model.dof;
  std::vector<const Matrix*> blocks{&mean};
  header = output_header(model);
  Matrix lo, hi;
  if (a.std) {
    for (int j = 1; j <= dof; ++j) header.push_back("std" + std::to_string(j));
    blocks.push_back(std);
  }
  if (a.has_interval) {
    const double z = normal_quantile(0.5 + a.interval / 2.0);
    lo = mean - z * *std;
    hi = mean + z * *std;
    for (int j = 1; j <= dof; ++j) header.push_back("lo" + std::to_string(j));
    for (int j = 1; j <= dof; ++j) header.push_back("hi" + std::to_string(j));
    blocks.push_back(&lo);
    blocks.push_back(&hi);
  }
  Matrix out(mean.rows(), static_cast<Index>(header.size()));
  Index c = 0;
  for (const Matrix* b : blocks) {
    out.middleCols(c, b->cols()) = *b;
    c += b->cols();
  }
  return out;
}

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

// The errors of one subset over every rank's rows, checked finite before
// anything is printed or written (agreed on every rank).
ErrorSummary subset_errors(const distributed::Communicator& world, const Matrix& predicted, const Matrix& tau,
                           bool metrics_file) {
  const ErrorSummary e = distributed::prediction_errors(world, predicted, tau);
  world.run([&] { require_finite_errors(e, metrics_file); });
  return e;
}

// The predictions table (--out) and the metrics CSV (--metrics-out, when
// asked for). One process: both committed together. Under mpirun every rank
// writes its rows of the table (one atomic file), then rank 0 the metrics.
void write_outputs(const distributed::Communicator& world, const PredictArgs& a, const std::vector<std::string>& header,
                   const Matrix& table, const std::string& csv) {
  if (world.size() > 1) {
    distributed::write_csv(world, a.out, header, table);
    world.run([&] {
      if (world.rank() != 0 || a.metrics_out.empty()) return;
      AtomicOutputFile file(a.metrics_out);
      file.stream() << csv;
      file.commit();
    });
    return;
  }
  AtomicOutputFile out(a.out);
  write_csv(out.stream(), header, table);
  std::optional<AtomicOutputFile> metrics;
  if (!a.metrics_out.empty()) {
    metrics.emplace(a.metrics_out);
    metrics->stream() << csv;
  }
  commit_all({&out, metrics ? &*metrics : nullptr});
}

// The model (read by every rank), refused for --std/--interval without its variance factors.
Model load_predicting_model(const PredictArgs& a, bool uncertain) {
  Model model = load_model(a.model);
  if (uncertain && !model.has_variance()) {
    throw DataError(a.model + ": " + model.missing_variance() + ": refit it with 'dynkern fit ... --store-variance' to use "
                    "--std or --interval");
  }
  return model;
}

// The reference set of --exclude-rows-of (read whole by every rank): it needs torques.
Dataset reference_rows(const PredictArgs& a) {
  Dataset other = read_dataset_csv(a.exclude_rows_of, TauColumns::Optional);
  if (!other.has_tau()) {
    throw DataError("--exclude-rows-of " + a.exclude_rows_of + ": no torque columns tau1..tau" +
                    std::to_string(other.dof) + " (rows are matched on their inputs and torques)");
  }
  return other;
}

// The kind of --std (checked) and --interval's level.
Uncertainty uncertainty_kind(const PredictArgs& a) {
  if (!a.std_kind.empty() && a.std_kind != "latent" && a.std_kind != "predictive") {
    throw_invalid("--std", "latent or predictive (no value: predictive)", "'" + a.std_kind + "'");
  }
  if (a.has_interval && !(a.interval > 0.0 && a.interval < 1.0)) {
    throw_invalid("--interval", "a coverage probability in (0, 1), e.g. 0.95", format_value(a.interval));
  }
  return a.std_kind.empty() ? Uncertainty::Predictive : parse_uncertainty(a.std_kind);
}

// The errors of the predictions (when the data have torques), over all rows
// and over the rows not in --exclude-rows-of, and the metrics file's text.
struct SubsetReport {
  std::optional<ErrorSummary> all, rest;
  std::int64_t kept = 0;  // rows not in the reference set, over all ranks
  std::string csv = "subset,joint,n,mse,nmse,rms,pe\n";
};

SubsetReport subset_report(const distributed::Communicator& world, const PredictArgs& a, const Dataset& data,
                           const Dataset& other, const Matrix& predicted, long total) {
  SubsetReport e;
  if (!data.has_tau()) return e;
  e.all = subset_errors(world, predicted, data.tau, !a.metrics_out.empty());
  append_metrics(e.csv, "all", total, *e.all);
  if (a.exclude_rows_of.empty()) return e;
  std::vector<Index> keep;
  world.run([&] {  // every rank looks up its own rows
    const std::vector<bool> found = rows_found_in(data, other);
    for (Index i = 0; i < data.size(); ++i) {
      if (!found[static_cast<std::size_t>(i)]) keep.push_back(i);
    }
  });
  e.kept = static_cast<std::int64_t>(keep.size());
  world.sum(&e.kept, 1);
  if (e.kept > 0) {
    e.rest = subset_errors(world, predicted(keep, Eigen::all), data.tau(keep, Eigen::all), !a.metrics_out.empty());
    append_metrics(e.csv, "not-in-reference", static_cast<long>(e.kept), *e.rest);
  }
  return e;
}

// Under mpirun every rank predicts its own rows of --data (CSV byte range or
// HDF5 rows); the errors are reduced over the ranks, rank 0 prints them and
// writes the metrics, the predictions file is written by all (each its rows).
void run_predict(const PredictArgs& a) {
  const bool uncertain = a.std || a.has_interval;
  const Uncertainty kind = uncertainty_kind(a);
  const distributed::Communicator& world = distributed::world();
  // Every file checked, everything computed, then the outputs written together.
  const CommandFiles files = CommandFiles()
                                 .input("--model", a.model)
                                 .input("--data", a.data)
                                 .input("--exclude-rows-of", a.exclude_rows_of)
                                 .output("--out", a.out)
                                 .output("--metrics-out", a.metrics_out);
  world.run([&] { files.check(); });
  std::FILE* report = files.writes_standard_output() && world.rank() == 0 ? stderr : stdout;
  apply_threads(a.threads);
  std::optional<Model> loaded;
  world.run([&] { loaded = load_predicting_model(a, uncertain); });
  const Model& model = *loaded;
  const distributed::LocalDataset local = distributed::read_dataset(world, a.data, TauColumns::Optional);
  const Dataset& data = local.data;
  const long total = static_cast<long>(local.rows.total);
  Dataset other;
  world.run([&] {
    check_data_fits_model(model, data, a.data, a.model);
    if ((!a.exclude_rows_of.empty() || !a.metrics_out.empty()) && !data.has_tau()) {
      throw InvalidArgument("--exclude-rows-of and --metrics-out need torque columns in " + a.data);
    }
    if (!a.exclude_rows_of.empty()) other = reference_rows(a);
  });
  Stopwatch clock;
  Matrix predicted, sd, table;
  std::vector<std::string> header;
  world.run([&] {
    if (uncertain) {
      PredictionWithStd p = model.predict_with_std(data.X, kind);
      if (p.status != Status::Successful) throw std::runtime_error(a.model + ": " + p.message);
      predicted = std::move(p.mean);
      sd = std::move(p.std);
    } else {
      predicted = model.predict(data.X);
    }
  });
  double seconds = clock.seconds();
  world.max(&seconds, 1);  // the slowest rank's
  world.run([&] {
    table = prediction_table(a, model, predicted, uncertain ? &sd : nullptr, header);
    require_finite(table, header, "the predictions",
                   "the model overflows on these inputs (the magnitudes of the inputs or of the model's training "
                   "torques are too large)");
  });

  const SubsetReport errors = subset_report(world, a, data, other, predicted, total);
  write_outputs(world, a, header, table, errors.csv);

  std::fprintf(report, "predict: %ld samples, N = %d, %.3f s (%.2f us per sample); predictions%s written to %s\n", total,
               model.dof, seconds, 1e6 * seconds / static_cast<double>(total),
               uncertain ? (std::string(" with ") + to_string(kind) + " std").c_str() : "", a.out.c_str());
  if (errors.all) print_errors(report, *errors.all, model.dof, data.general());
  if (!a.exclude_rows_of.empty()) {
    std::fprintf(report, "rows not in %s: %ld of %ld (%ld rows are exact duplicates)\n", a.exclude_rows_of.c_str(),
                 static_cast<long>(errors.kept), total, total - static_cast<long>(errors.kept));
    if (errors.rest) {
      print_errors(report, *errors.rest, model.dof, data.general());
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
  cmd->add_option("--data", args->data,
                  "CSV with q1..qN, qd1..qdN, qdd1..qddN (tau1..tauN optional: errors are printed), or HDF5 (.h5: "
                  "datasets q, qd, qdd[, tau])")
      ->required();
  cmd->add_option("--out", args->out, "output CSV of predicted tau1..tauN (general data: y1..yk; '-': standard output; the report then goes to standard error)")->required();
  cmd->add_option("--exclude-rows-of", args->exclude_rows_of,
                  "also report errors on the rows of --data that do not occur (inputs and torques identical) in this CSV, "
                  "e.g. the training set");
  cmd->add_option("--metrics-out", args->metrics_out,
                  "write the errors as CSV: subset,joint,n,mse,nmse,rms,pe (nmse = mse / variance of the targets)");
  auto* std_opt = cmd->add_option("--std", args->std_kind,
                                  "add std1..stdN: the standard deviation of a new measured torque (predictive, the "
                                  "default) or, with '--std latent', of the model's function alone; needs a model "
                                  "fitted with --store-variance")
                       ->expected(0, 1);
  auto* interval = cmd->add_option("--interval", args->interval,
                                   "add lo1..loN, hi1..hiN: the central interval of this probability, e.g. 0.95 "
                                   "(of a new measurement; of the function with --std latent)");
  cmd->add_option("--threads", args->threads, "threads (0 = all cores)")->capture_default_str();
  cmd->callback([args, std_opt, interval] {
    args->std = std_opt->count() > 0;
    args->has_interval = interval->count() > 0;
    run_predict(*args);
  });
}

}  // namespace dynkern::cli
