#include "experiment/unit.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "dynkern/core/error.hpp"
#include "dynkern/core/metrics.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/selection/cv.hpp"

namespace dynkern::experiment_detail {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The most frequent value (ties: the first seen) of `values[first, last)`.
double mode_of(const std::vector<double>& values, std::size_t first, std::size_t last) {
  double best = values[first];
  int best_count = 0;
  for (std::size_t i = first; i < last; ++i) {
    int count = 0;
    for (std::size_t j = first; j < last; ++j) count += values[j] == values[i];
    if (count > best_count) {
      best_count = count;
      best = values[i];
    }
  }
  return best;
}

std::string describe_unit(const ExperimentConfig& config, int dof, int robot, KernelType k, KernelVariant v) {
  return "N=" + std::to_string(dof) + " robot " + std::to_string(robot) + " " + to_string(k) +
         (config.variants.size() > 1 ? std::string(" ") + to_string(v) : "");
}

// Condition c's row: the refit model tested on the condition's test set,
// against its targets and against the noise-free ones.
ResultRow test_row(const ExperimentConfig& config, const RobotData& data, std::size_t c, KernelType k, KernelVariant v,
                   const UnitFit& fit) {
  const ConditionData& d = data.conditions[c];
  const auto t0 = Clock::now();
  const Matrix pred = fit.models[c]->predict(d.test.data.X);
  const double predict_seconds = since(t0);
  const ErrorSummary noisy = prediction_errors(pred, d.test.data.tau);
  const ErrorSummary clean = prediction_errors(pred, d.test.clean_tau);
  ResultRow row;
  row.condition = config.conditions[c];
  row.dof = data.dof;
  row.robot = data.robot;
  row.kernel = k;
  row.variant = v;
  row.rms = noisy.rms_all;
  row.pe = noisy.peak_all;
  row.rms_clean = clean.rms_all;
  row.pe_clean = clean.peak_all;
  for (int j = 0; j < data.dof; ++j) {
    const ChosenJoint& s = fit.chosen[c * static_cast<std::size_t>(data.dof) + static_cast<std::size_t>(j)];
    row.sigma.push_back(s.sigma);
    if (k == KernelType::Mkl) {
      row.sigma_rbfs.push_back(s.sigma_rbfs);
      row.delta.push_back(s.delta);
    }
    row.lambda.push_back(s.lambda);
  }
  row.fit_seconds = fit.cv_seconds + fit.refit_seconds[c];
  row.predict_us_per_sample = 1e6 * predict_seconds / static_cast<double>(config.test);
  return row;
}

}  // namespace

void SigmaInheritance::record_search(KernelType kernel, const std::vector<double>& sigma_per_output, int dof) {
  std::vector<double>& per_condition = sigma_[kernel];
  per_condition.clear();
  const auto n = static_cast<std::size_t>(dof);
  for (std::size_t c0 = 0; c0 < sigma_per_output.size(); c0 += n) {
    per_condition.push_back(mode_of(sigma_per_output, c0, c0 + n));
  }
}

void SigmaInheritance::record_rows(KernelType kernel, const std::vector<ResultRow>& rows) {
  std::vector<double>& per_condition = sigma_[kernel];
  per_condition.clear();
  for (const ResultRow& r : rows) per_condition.push_back(mode_of(r.sigma, 0, r.sigma.size()));
}

std::vector<std::pair<double, double>> SigmaInheritance::mkl_pairs() const {
  std::vector<std::pair<double, double>> pairs;
  const auto pol = sigma_.find(KernelType::Pol);
  const auto rbfs = sigma_.find(KernelType::Rbfs);
  if (pol == sigma_.end() || rbfs == sigma_.end() || pol->second.size() != rbfs->second.size()) return pairs;
  for (std::size_t c = 0; c < pol->second.size(); ++c) {
    const std::pair<double, double> pair{pol->second[c], rbfs->second[c]};
    if (std::find(pairs.begin(), pairs.end(), pair) == pairs.end()) pairs.push_back(pair);
  }
  return pairs;
}

UnitFit fit_unit(const ExperimentConfig& config, const RobotData& data, KernelType kernel, KernelVariant variant,
                 const std::vector<std::pair<double, double>>& inherited_pairs, const std::vector<bool>& needed,
                 const std::string& what) {
  CvOptions o;
  o.kernel = kernel;
  if (variant == KernelVariant::Invariant) o.ignore_q_options = {{1}};
  o.grid = config.grids[static_cast<std::size_t>(kernel)];
  if (kernel == KernelType::Mkl && o.grid.sigma.empty() && o.grid.sigma_rbfs.empty()) o.grid.sigma_pairs = inherited_pairs;
  o.folds = config.folds;
  o.seed = data.fold_seed;
  UnitFit out;
  const auto t0 = Clock::now();
  const CvResult cv = cross_validate(data.X(), data.Y, o);
  out.cv_seconds = since(t0);
  const std::vector<JointSpec> chosen = cv.chosen();
  for (const JointSpec& s : chosen) out.chosen.push_back({s.kernel.sigma, s.kernel.sigma_rbfs, s.kernel.delta, s.lambda});
  out.models.resize(needed.size());
  out.refit_seconds.assign(needed.size(), 0.0);
  const auto N = static_cast<std::ptrdiff_t>(data.dof);
  for (std::size_t c = 0; c < needed.size(); ++c) {
    if (!needed[c]) continue;
    FitOptions fo;
    const auto first = chosen.begin() + static_cast<std::ptrdiff_t>(c) * N;
    fo.joints.assign(first, first + N);
    const auto t1 = Clock::now();
    FitResult fit = fit_model(data.conditions[c].train.data, fo);
    out.refit_seconds[c] = since(t1);
    if (fit.status != Status::Successful) throw std::runtime_error(what + ": refit failed: " + fit.message);
    out.models[c] = std::move(fit.model);
  }
  return out;
}

void run_unit(const ExperimentConfig& config, const RobotData& data, KernelType kernel, KernelVariant variant,
              SigmaInheritance& inherited, const UnitSinks& sinks) {
  const std::string what = describe_unit(config, data.dof, data.robot, kernel, variant);
  std::vector<bool> needed;  // per condition: still missing its row
  for (Condition c : config.conditions) needed.push_back(!sinks.store.has(row_key(c, data.dof, data.robot, kernel, variant)));
  if (std::none_of(needed.begin(), needed.end(), [](bool b) { return b; })) {
    std::vector<ResultRow> rows;
    for (Condition c : config.conditions) {
      for (ResultRow& r : sinks.store.find(row_key(c, data.dof, data.robot, kernel, variant))) rows.push_back(std::move(r));
    }
    inherited.record_rows(kernel, rows);
    sinks.counter.finished(1, what + " (done before)");
    return;
  }
  const UnitFit fit = fit_unit(config, data, kernel, variant, inherited.mkl_pairs(), needed, what);
  std::vector<ResultRow> rows;
  for (std::size_t c = 0; c < needed.size(); ++c) {
    if (needed[c]) rows.push_back(test_row(config, data, c, kernel, variant, fit));
  }
  std::vector<double> sigma;
  for (const ChosenJoint& s : fit.chosen) sigma.push_back(s.sigma);
  inherited.record_search(kernel, sigma, data.dof);
  sinks.store.add(std::move(rows));
  sinks.counter.finished(1, what);
}

}  // namespace dynkern::experiment_detail
