// The paper's experiment (SPEC §5) as a list of named steps: open the
// results store (resume), then per robot simulate its data and run its
// units — a kernel × variant each, the variants side by side in lanes —
// and last write the report. The steps live in this directory:
// results_store (results.csv, config.json, the lock), robot_data (the data-set
// builder), unit (σ inheritance, cross-validation, refit, rows), lanes (one
// thread per variant) and report.cpp (summary.csv, summary.md).
#include "dynkern/experiment/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "experiment/lanes.hpp"
#include "experiment/results_store.hpp"
#include "experiment/robot_data.hpp"
#include "experiment/unit.hpp"

namespace dynkern {

const char* to_string(Condition c) { return c == Condition::Ideal ? "ideal" : "friction-noise"; }

Condition parse_condition(const std::string& name) {
  if (name == "ideal") return Condition::Ideal;
  if (name == "friction-noise") return Condition::FrictionNoise;
  throw_invalid("condition", "ideal or friction-noise", "'" + name + "'");
}

const char* to_string(KernelVariant v) { return v == KernelVariant::Paper ? "paper" : "invariant"; }

KernelVariant parse_variant(const std::string& name) {
  if (name == "paper") return KernelVariant::Paper;
  if (name == "invariant") return KernelVariant::Invariant;
  throw_invalid("variant", "paper or invariant", "'" + name + "'");
}

std::vector<std::string> result_columns() {
  return {"condition", "dof",   "robot",      "kernel", "variant", "rms",         "pe",
          "rms_clean", "pe_clean", "sigma", "sigma_rbfs", "delta", "lambda", "fit_seconds",
          "predict_us_per_sample"};
}

ExperimentConfig ExperimentConfig::preset(const std::string& name) {
  ExperimentConfig c;
  if (name == "quick") return c;
  if (name == "paper") {
    c.dofs = {1, 2, 3, 4, 5, 6, 7};
    c.robots = 5;
    c.train = 5000;
    c.test = 5000;
    return c;
  }
  throw_invalid("preset", "quick or paper", "'" + name + "'");
}

void ExperimentConfig::validate() const {
  if (dofs.empty()) throw_invalid("dof", "at least one DOF", "none");
  for (int d : dofs) {
    if (d < 1 || d > 32) throw_invalid("dof", "values in [1, 32]", std::to_string(d));
  }
  if (robots < 1) throw_invalid("robots", ">= 1", std::to_string(robots));
  if (folds < 2) throw_invalid("folds", ">= 2", std::to_string(folds));
  if (train < folds) throw_invalid("train", ">= the number of folds (" + std::to_string(folds) + ")", std::to_string(train));
  if (test < 1) throw_invalid("test", ">= 1", std::to_string(test));
  if (conditions.empty()) throw_invalid("conditions", "at least one", "none");
  if (kernels.empty()) throw_invalid("kernels", "at least one", "none");
  if (variants.empty()) throw_invalid("variants", "at least one", "none");
  // A repeated entry would compute (and, with side-by-side variants, write) a unit twice.
  auto check_distinct = [](const auto& values, const char* what) {
    for (std::size_t i = 0; i < values.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        if (values[i] == values[j]) throw_invalid(what, "distinct values", "a repeated value");
      }
    }
  };
  check_distinct(dofs, "dof");
  check_distinct(conditions, "conditions");
  check_distinct(kernels, "kernels");
  check_distinct(variants, "variants");
  if (!(noise >= 0.0) || !std::isfinite(noise)) throw_invalid("noise", "a finite value >= 0", format_value(noise));
  if (grids.size() != 4) throw_invalid("grids", "one per kernel type (4)", std::to_string(grids.size()));
}

std::string ExperimentConfig::describe() const {
  nlohmann::json j;
  j["seed"] = seed;
  j["train"] = train;
  j["test"] = test;
  j["folds"] = folds;
  j["noise"] = noise;
  nlohmann::json g = nlohmann::json::object();
  for (int k = 0; k < 4; ++k) {
    const CvGrid& grid = grids[static_cast<std::size_t>(k)];
    g[to_string(static_cast<KernelType>(k))] = {
        {"sigma", grid.sigma}, {"sigma_rbfs", grid.sigma_rbfs}, {"delta", grid.delta}, {"lambda", grid.lambda}};
  }
  j["grids"] = g;
  return j.dump();
}

namespace {

using namespace experiment_detail;

// Whether every (condition, kernel, variant) row of this robot is stored.
bool robot_done(const ExperimentConfig& config, const ResultsStore& store, int dof, int robot) {
  for (KernelType k : config.kernels) {
    for (KernelVariant v : config.variants) {
      for (Condition c : config.conditions) {
        if (!store.has(row_key(c, dof, robot, k, v))) return false;
      }
    }
  }
  return true;
}

// One robot: its data, then its units, each variant a lane running the
// kernels in order (mkl after pol and rbfs, whose σ it may inherit).
void run_robot(const ExperimentConfig& config, int dof, int robot, const UnitSinks& sinks) {
  const int units = static_cast<int>(config.kernels.size() * config.variants.size());
  if (robot_done(config, sinks.store, dof, robot)) {
    sinks.counter.finished(units, "N=" + std::to_string(dof) + " robot " + std::to_string(robot) + " (done before)");
    return;
  }
  const RobotData data = simulate_robot(config, dof, robot);
  std::vector<KernelType> kernels = config.kernels;
  std::sort(kernels.begin(), kernels.end());
  run_lanes(config.variants.size(), lane_count(config), [&](std::size_t lane, const StopFlag& stop) {
    SigmaInheritance inherited;
    for (KernelType k : kernels) {
      if (stop) return;
      run_unit(config, data, k, config.variants[lane], inherited, sinks);
    }
  });
}

}  // namespace

std::vector<ResultRow> run_experiment(const ExperimentConfig& config, const std::string& out_dir,
                                      const ExperimentProgress& progress) {
  config.validate();
  ResultsStore store(config.describe(), out_dir);
  UnitCounter counter(static_cast<int>(config.dofs.size()) * config.robots * static_cast<int>(config.kernels.size()) *
                          static_cast<int>(config.variants.size()),
                      progress);
  for (int dof : config.dofs) {
    for (int robot = 1; robot <= config.robots; ++robot) run_robot(config, dof, robot, {store, counter});
  }
  const std::vector<ResultRow> rows = store.finish();
  write_summaries(rows, out_dir);
  return rows;
}

}  // namespace dynkern
