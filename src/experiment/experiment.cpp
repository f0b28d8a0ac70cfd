// The paper's experiment (SPEC §5) as a list of named steps: open the
// results store (resume), then per robot simulate its data and run its
// units — a kernel × variant each, the variants side by side in lanes —
// and last write the report. The steps live in this directory:
// results_store (results.csv, config.json, the lock), robot_data (the data-set
// builder), unit (σ inheritance, cross-validation, refit, rows), lanes (one
// thread per variant) and report.cpp (summary.csv, summary.md). Under MPI
// the robots are dealt to the ranks and their rows exchanged at the end.
#include "dynkern/experiment/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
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

// A result row as numbers (for the ranks' exchange): its fields in order,
// each per-joint list as its length and values.
void append_row(std::vector<double>& out, const ResultRow& r) {
  out.insert(out.end(), {static_cast<double>(r.condition), static_cast<double>(r.dof), static_cast<double>(r.robot),
                         static_cast<double>(r.kernel), static_cast<double>(r.variant), r.rms, r.pe, r.rms_clean,
                         r.pe_clean, r.fit_seconds, r.predict_us_per_sample});
  for (const std::vector<double>* v : {&r.sigma, &r.sigma_rbfs, &r.delta, &r.lambda}) {
    out.push_back(static_cast<double>(v->size()));
    out.insert(out.end(), v->begin(), v->end());
  }
}

ResultRow row_from(const std::vector<double>& in, std::size_t& at) {
  ResultRow r;
  r.condition = static_cast<Condition>(static_cast<int>(in[at]));
  r.dof = static_cast<int>(in[at + 1]);
  r.robot = static_cast<int>(in[at + 2]);
  r.kernel = static_cast<KernelType>(static_cast<int>(in[at + 3]));
  r.variant = static_cast<KernelVariant>(static_cast<int>(in[at + 4]));
  r.rms = in[at + 5];
  r.pe = in[at + 6];
  r.rms_clean = in[at + 7];
  r.pe_clean = in[at + 8];
  r.fit_seconds = in[at + 9];
  r.predict_us_per_sample = in[at + 10];
  at += 11;
  for (std::vector<double>* v : {&r.sigma, &r.sigma_rbfs, &r.delta, &r.lambda}) {
    const auto count = static_cast<std::size_t>(in[at++]);
    v->assign(in.begin() + static_cast<std::ptrdiff_t>(at), in.begin() + static_cast<std::ptrdiff_t>(at + count));
    at += count;
  }
  return r;
}

// Adds every other rank's new rows to `store` (one collective gather).
void exchange_rows(const distributed::Communicator& comm, ResultsStore& store) {
  std::vector<double> fresh;
  for (const ResultRow& r : store.added()) append_row(fresh, r);
  const std::vector<double> all = comm.gather(fresh.data(), fresh.size());
  std::vector<ResultRow> others;
  for (std::size_t at = 0; at < all.size();) {
    ResultRow r = row_from(all, at);
    if (!store.has(key_of(r))) others.push_back(std::move(r));
  }
  comm.run([&] { store.add(std::move(others)); });
}

}  // namespace

std::vector<ResultRow> run_experiment(const ExperimentConfig& config, const std::string& out_dir,
                                      const ExperimentProgress& progress) {
  return run_experiment(distributed::self(), config, out_dir, progress);
}

std::vector<ResultRow> run_experiment(const distributed::Communicator& comm, const ExperimentConfig& config,
                                      const std::string& out_dir, const ExperimentProgress& progress) {
  comm.run([&] { config.validate(); });
  // Rank 0 opens the store first (creating the directory and config.json),
  // then the others read it (a shared file system): only rank 0 writes.
  std::optional<ResultsStore> store;
  comm.run([&] {
    if (comm.rank() == 0) store.emplace(config.describe(), out_dir);
  });
  comm.run([&] {
    if (comm.rank() != 0) store.emplace(config.describe(), out_dir, false);
  });
  // This rank's robots: (N, robot) group g goes to rank g mod P.
  const auto mine = [&](int group) { return group % comm.size() == comm.rank(); };
  const auto groups = static_cast<int>(config.dofs.size()) * config.robots;
  int own = 0;
  for (int g = 0; g < groups; ++g) own += mine(g);
  UnitCounter counter(own * static_cast<int>(config.kernels.size()) * static_cast<int>(config.variants.size()),
                      progress);
  std::exception_ptr error;  // this rank's failure, agreed with the others' after the loop
  try {
    int group = -1;
    for (int dof : config.dofs) {
      for (int robot = 1; robot <= config.robots; ++robot) {
        if (mine(++group)) run_robot(config, dof, robot, {*store, counter});
      }
    }
  } catch (...) {
    error = std::current_exception();
  }
  comm.check(error);
  if (comm.size() > 1) exchange_rows(comm, *store);
  std::vector<ResultRow> rows;
  comm.run([&] {
    rows = store->finish();
    if (comm.rank() == 0) write_summaries(rows, out_dir);
  });
  return rows;
}

}  // namespace dynkern
