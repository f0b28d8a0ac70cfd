#include "dynkern/experiment/experiment.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <exception>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "dynkern/core/error.hpp"
#include "dynkern/core/metrics.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"

namespace dynkern {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Seeds of a robot's random quantities: stream (dof, robot, purpose) of the experiment seed.
std::uint64_t derived_seed(std::uint64_t seed, int dof, int robot, int purpose) {
  return Rng(seed, static_cast<std::uint64_t>(dof) * 1000003ULL + static_cast<std::uint64_t>(robot) * 16ULL +
                       static_cast<std::uint64_t>(purpose))
      .next_u64();
}

std::string join(const std::vector<double>& v) {
  std::string s;
  char buffer[32];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, "%.17g", v[i]);  // exact: a resumed run inherits σ from these
    s += (i ? ";" : "") + std::string(buffer);
  }
  return s;
}

std::vector<double> split_numbers(const std::string& s) {
  std::vector<double> v;
  if (s.empty()) return v;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ';')) v.push_back(std::stod(item));
  return v;
}

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

using Key = std::tuple<int, int, int, int, int>;  // condition, dof, robot, kernel, variant
Key key_of(const ResultRow& r) {
  return {static_cast<int>(r.condition), r.dof, r.robot, static_cast<int>(r.kernel), static_cast<int>(r.variant)};
}

void write_results(const std::vector<ResultRow>& rows, const std::string& path) {
  AtomicOutputFile file(path);
  auto& out = file.stream();
  const auto cols = result_columns();
  for (std::size_t c = 0; c < cols.size(); ++c) out << (c ? "," : "") << cols[c];
  out << '\n';
  for (const ResultRow& r : rows) {
    out << to_string(r.condition) << ',' << r.dof << ',' << r.robot << ',' << to_string(r.kernel) << ','
        << to_string(r.variant) << ',' << num(r.rms) << ',' << num(r.pe) << ',' << num(r.rms_clean) << ','
        << num(r.pe_clean) << ',' << join(r.sigma) << ',' << join(r.sigma_rbfs) << ',' << join(r.delta) << ','
        << join(r.lambda) << ',' << num(r.fit_seconds) << ',' << num(r.predict_us_per_sample) << '\n';
  }
  file.commit();
}

struct Stats {
  double mean = 0, sd = 0, min = 0, max = 0;
};
Stats stats_of(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(s.sd / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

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

// The σ an mkl search inherits from a pol or rbfs search, per condition (in
// the order of the conditions): that condition's most frequent choice.
std::vector<double> inherited_sigmas(const std::vector<JointSpec>& chosen, int dof) {
  std::vector<double> sig;
  for (const JointSpec& s : chosen) sig.push_back(s.kernel.sigma);
  std::vector<double> out;
  for (std::size_t c0 = 0; c0 < sig.size(); c0 += static_cast<std::size_t>(dof)) {
    out.push_back(mode_of(sig, c0, c0 + static_cast<std::size_t>(dof)));
  }
  return out;
}

}  // namespace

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

std::vector<ResultRow> read_results(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot read '" + path + "'");
  std::string line;
  std::getline(in, line);
  std::string expected;
  for (const auto& c : result_columns()) expected += (expected.empty() ? "" : ",") + c;
  if (line != expected) throw DataError(path + ":1: not a dynkern results file (unexpected header)");
  std::vector<ResultRow> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream s(line);
    std::string item;
    while (std::getline(s, item, ',')) f.push_back(item);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    if (f.size() != result_columns().size()) {
      throw DataError(path + ":" + std::to_string(line_no) + ": expected " + std::to_string(result_columns().size()) +
                      " fields, got " + std::to_string(f.size()));
    }
    try {
      ResultRow r;
      r.condition = parse_condition(f[0]);
      r.dof = std::stoi(f[1]);
      r.robot = std::stoi(f[2]);
      r.kernel = parse_kernel_type(f[3]);
      r.variant = parse_variant(f[4]);
      r.rms = std::stod(f[5]);
      r.pe = std::stod(f[6]);
      r.rms_clean = std::stod(f[7]);
      r.pe_clean = std::stod(f[8]);
      r.sigma = split_numbers(f[9]);
      r.sigma_rbfs = split_numbers(f[10]);
      r.delta = split_numbers(f[11]);
      r.lambda = split_numbers(f[12]);
      r.fit_seconds = std::stod(f[13]);
      r.predict_us_per_sample = std::stod(f[14]);
      rows.push_back(std::move(r));
    } catch (const std::exception& e) {
      throw DataError(path + ":" + std::to_string(line_no) + ": malformed row (" + e.what() + ")");
    }
  }
  return rows;
}

void write_summaries(const std::vector<ResultRow>& rows, const std::string& out_dir) {
  // Group by (condition, variant, kernel, dof).
  using G = std::tuple<int, int, int, int>;
  std::map<G, std::vector<const ResultRow*>> groups;
  for (const ResultRow& r : rows) {
    groups[{static_cast<int>(r.condition), static_cast<int>(r.variant), static_cast<int>(r.kernel), r.dof}].push_back(&r);
  }
  {
    AtomicOutputFile file(out_dir + "/summary.csv");
    auto& out = file.stream();
    out << "condition,variant,kernel,dof,robots";
    for (const char* m : {"rms", "pe", "rms_clean", "pe_clean"}) {
      out << ',' << m << "_mean," << m << "_sd," << m << "_min," << m << "_max," << m << "_db";
    }
    out << ",fit_seconds_mean,predict_us_per_sample_mean\n";
    for (const auto& [g, rs] : groups) {
      out << to_string(static_cast<Condition>(std::get<0>(g))) << ',' << to_string(static_cast<KernelVariant>(std::get<1>(g)))
          << ',' << to_string(static_cast<KernelType>(std::get<2>(g))) << ',' << std::get<3>(g) << ',' << rs.size();
      for (int m = 0; m < 4; ++m) {
        std::vector<double> v;
        for (const ResultRow* r : rs) v.push_back(m == 0 ? r->rms : m == 1 ? r->pe : m == 2 ? r->rms_clean : r->pe_clean);
        const Stats s = stats_of(v);
        out << ',' << num(s.mean) << ',' << num(s.sd) << ',' << num(s.min) << ',' << num(s.max) << ','
            << num(to_db(s.mean));
      }
      std::vector<double> fit, pred;
      for (const ResultRow* r : rs) {
        fit.push_back(r->fit_seconds);
        pred.push_back(r->predict_us_per_sample);
      }
      out << ',' << num(stats_of(fit).mean) << ',' << num(stats_of(pred).mean) << '\n';
    }
    file.commit();
  }
  // summary.md: per condition and measure, a DOF × kernel table (mean over robots, and dB).
  AtomicOutputFile file(out_dir + "/summary.md");
  auto& md = file.stream();
  md << "# dynkern experiment summary\n\nMean over robots; dB = 20·log10(mean). Generated by `dynkern experiment`.\n";
  std::vector<int> conds, variants, kernels, dofs;
  for (const auto& [g, rs] : groups) {
    auto add = [](std::vector<int>& v, int x) {
      if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
    };
    add(conds, std::get<0>(g));
    add(variants, std::get<1>(g));
    add(kernels, std::get<2>(g));
    add(dofs, std::get<3>(g));
  }
  std::sort(dofs.begin(), dofs.end());
  std::sort(kernels.begin(), kernels.end());
  std::sort(variants.begin(), variants.end());
  const char* names[4] = {"RMS", "PE", "RMS vs noise-free targets", "PE vs noise-free targets"};
  for (int c : conds) {
    for (int m = 0; m < 4; ++m) {
      if (m >= 2 && c == static_cast<int>(Condition::Ideal)) continue;  // identical to the first two
      md << "\n## " << to_string(static_cast<Condition>(c)) << ": " << names[m] << "\n\n| N |";
      for (int v : variants) {
        for (int k : kernels) {
          md << ' ' << to_string(static_cast<KernelType>(k));
          if (variants.size() > 1) md << " (" << to_string(static_cast<KernelVariant>(v)) << ")";
          md << " |";
        }
      }
      md << "\n|---|";
      for (std::size_t i = 0; i < variants.size() * kernels.size(); ++i) md << "---|";
      md << '\n';
      for (int d : dofs) {
        md << "| " << d << " |";
        for (int v : variants) {
          for (int k : kernels) {
            const auto it = groups.find({c, v, k, d});
            if (it == groups.end()) {
              md << " – |";
              continue;
            }
            std::vector<double> vals;
            for (const ResultRow* r : it->second) vals.push_back(m == 0 ? r->rms : m == 1 ? r->pe : m == 2 ? r->rms_clean : r->pe_clean);
            const double mean = stats_of(vals).mean;
            char cell[64];
            std::snprintf(cell, sizeof cell, " %.3g (%.1f dB) |", mean, to_db(mean));
            md << cell;
          }
        }
        md << '\n';
      }
    }
  }
  file.commit();
}

namespace {

// Variants computed side by side (below): as many as there are threads when
// there are no more threads than variants, else one at a time.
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

int variant_lanes(const ExperimentConfig& config) {
  const int variants = static_cast<int>(config.variants.size());
  const int threads = num_threads();
  return variants > 1 && threads > 1 && threads <= variants ? threads : 1;
}

}  // namespace

std::vector<ResultRow> run_experiment(const ExperimentConfig& config, const std::string& out_dir,
                                      const ExperimentProgress& progress) {
  return run_experiment(distributed::self(), config, out_dir, progress);
}

std::vector<ResultRow> run_experiment(const distributed::Communicator& comm, const ExperimentConfig& config,
                                      const std::string& out_dir, const ExperimentProgress& progress) {
  const std::string results_path = out_dir + "/results.csv";
  const std::string config_path = out_dir + "/config.json";
  const std::string identity = config.describe();
  std::vector<ResultRow> rows;
  comm.run([&] {
    config.validate();
    if (comm.rank() == 0) std::filesystem::create_directories(out_dir);
  });
  comm.run([&] {  // every rank sees the directory rank 0 made (a shared file system)
    if (std::filesystem::exists(results_path)) {
      std::ifstream in(config_path);
      std::string previous((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      while (!previous.empty() && (previous.back() == '\n')) previous.pop_back();
      if (previous != identity) {
        throw InvalidArgument(out_dir + " holds results of another configuration (" + config_path +
                              "): choose another --out directory or remove it");
      }
      rows = read_results(results_path);
    } else if (comm.rank() == 0) {
      AtomicOutputFile file(config_path);
      file.stream() << identity << '\n';
      file.commit();
    }
  });
  const std::size_t before = rows.size();  // rows[before..] are this rank's new ones
  std::map<Key, bool> done;
  for (const ResultRow& r : rows) done[key_of(r)] = true;

  // This rank's (N, robot) groups: group g goes to rank g mod P.
  const auto mine = [&](int group) { return group % comm.size() == comm.rank(); };
  int groups = 0;
  for (std::size_t d = 0; d < config.dofs.size(); ++d) {
    for (int robot = 1; robot <= config.robots; ++robot) groups += mine(static_cast<int>(d) * config.robots + robot - 1);
  }
  const int total = groups * static_cast<int>(config.kernels.size()) * static_cast<int>(config.variants.size());
  int units = 0;
  int group = -1;
  std::exception_ptr error;  // this rank's failure, agreed with the others' after the loop
  try {
    for (int N : config.dofs) {
      for (int robot = 1; robot <= config.robots; ++robot) {
        if (!mine(++group)) continue;
        auto key = [&](Condition c, KernelType k, KernelVariant v) {
          return Key{static_cast<int>(c), N, robot, static_cast<int>(k), static_cast<int>(v)};
        };
        // Which (kernel, variant) units still miss a row for some condition.
        auto unit_done = [&](KernelType k, KernelVariant v) {
          for (Condition c : config.conditions) {
            if (!done.count(key(c, k, v))) return false;
          }
          return true;
        };
        bool any = false;
        for (KernelType k : config.kernels) {
          for (KernelVariant v : config.variants) any = any || !unit_done(k, v);
        }
        if (!any) {
          units += static_cast<int>(config.kernels.size() * config.variants.size());
          if (progress) progress(units, total, "N=" + std::to_string(N) + " robot " + std::to_string(robot) + " (done before)");
          continue;
        }
        const RobotModel robot_model = random_robot(N, derived_seed(config.seed, N, robot, 0));
        const std::uint64_t train_seed = derived_seed(config.seed, N, robot, 1);
        const std::uint64_t test_seed = derived_seed(config.seed, N, robot, 2);
        const std::uint64_t fold_seed = derived_seed(config.seed, N, robot, 3);
        struct Sets {
          SimulatedData train, test;
        };
        std::vector<Sets> sets;
        for (Condition c : config.conditions) {
          SimulationOptions so;
          so.friction = c == Condition::FrictionNoise;
          so.normalize = true;
          so.noise = c == Condition::FrictionNoise ? config.noise : 0.0;
          RobotModel r = robot_model;
          Sets s;
          s.train = simulate(r, config.train, train_seed, StateSampling{}, so);
          r.set_torque_scale(s.train.torque_scale, so.friction);  // the test set is normalised like the training set
          s.test = simulate(r, config.test, test_seed, StateSampling{}, so);
          sets.push_back(std::move(s));
        }
        // The conditions share their states: one cross-validation serves them all.
        const Matrix& X = sets.front().train.data.X;
        Matrix Y(X.rows(), N * static_cast<Index>(sets.size()));
        for (std::size_t c = 0; c < sets.size(); ++c) Y.middleCols(static_cast<Index>(c) * N, N) = sets[c].train.data.tau;

        // pol and rbfs run before mkl: an mkl search without its own σ grids
        // inherits their choices (docs/results.md, "Grids").
        std::vector<KernelType> kernels = config.kernels;
        std::sort(kernels.begin(), kernels.end());
        std::map<std::pair<int, int>, std::vector<double>> inherited;  // (kernel, variant) → σ values
        // One variant's kernels, in order (mkl after pol and rbfs, whose choices
        // it may inherit). Everything shared — rows, done, inherited, units,
        // results.csv, progress — is touched under `mutex` only.
        std::mutex mutex;
        std::atomic<bool> failed{false};  // a lane threw: the other stops at its next unit
        auto run_variant = [&](KernelVariant v) {
          for (KernelType k : kernels) {
            if (failed) return;
            const std::string what = "N=" + std::to_string(N) + " robot " + std::to_string(robot) + " " + to_string(k) +
                                     (config.variants.size() > 1 ? std::string(" ") + to_string(v) : "");
            CvOptions o;
            std::vector<bool> needed(sets.size(), false);  // conditions still missing a row
            {
              const std::lock_guard<std::mutex> lock(mutex);
              if (unit_done(k, v)) {
                // What an mkl search inherits from this finished unit, rebuilt from its rows.
                std::vector<double> sig;
                for (Condition c : config.conditions) {
                  for (const ResultRow& r : rows) {
                    if (key_of(r) == key(c, k, v)) {
                      sig.push_back(mode_of(r.sigma, 0, r.sigma.size()));
                    }
                  }
                }
                inherited[{static_cast<int>(k), static_cast<int>(v)}] = sig;
                ++units;
                if (progress) progress(units, total, what + " (done before)");
                continue;
              }
              for (std::size_t c = 0; c < sets.size(); ++c) {
                needed[c] = !done.count(key(config.conditions[c], k, v));
              }
              o.kernel = k;
              if (v == KernelVariant::Invariant) o.ignore_q_options = {{1}};
              o.grid = config.grids[static_cast<std::size_t>(k)];
              if (k == KernelType::Mkl && o.grid.sigma.empty() && o.grid.sigma_rbfs.empty()) {
                // Each condition's (pol σ, rbfs σ) pair: the two kernels' most frequent choices.
                const auto pol = inherited.find({static_cast<int>(KernelType::Pol), static_cast<int>(v)});
                const auto rbfs = inherited.find({static_cast<int>(KernelType::Rbfs), static_cast<int>(v)});
                if (pol != inherited.end() && rbfs != inherited.end() && pol->second.size() == rbfs->second.size()) {
                  for (std::size_t c = 0; c < pol->second.size(); ++c) {
                    const std::pair<double, double> pair{pol->second[c], rbfs->second[c]};
                    if (std::find(o.grid.sigma_pairs.begin(), o.grid.sigma_pairs.end(), pair) == o.grid.sigma_pairs.end()) {
                      o.grid.sigma_pairs.push_back(pair);
                    }
                  }
                }
              }
            }
            o.folds = config.folds;
            o.seed = fold_seed;
            const auto t0 = Clock::now();
            const CvResult cv = cross_validate(X, Y, o);
            const double cv_seconds = since(t0);
            const std::vector<JointSpec> chosen = cv.chosen();
            std::vector<ResultRow> unit_rows;
            for (std::size_t c = 0; c < sets.size(); ++c) {
              if (!needed[c]) continue;
              FitOptions fo;
              fo.joints.assign(chosen.begin() + static_cast<std::ptrdiff_t>(c) * N,
                               chosen.begin() + static_cast<std::ptrdiff_t>(c + 1) * N);
              const auto t1 = Clock::now();
              const FitResult fit = fit_model(sets[c].train.data, fo);
              const double refit_seconds = since(t1);
              if (fit.status != Status::Successful) {
                throw std::runtime_error(what + ": refit failed: " + fit.message);
              }
              const auto t2 = Clock::now();
              const Matrix pred = fit.model.predict(sets[c].test.data.X);
              const double predict_seconds = since(t2);
              const ErrorSummary noisy = prediction_errors(pred, sets[c].test.data.tau);
              const ErrorSummary clean = prediction_errors(pred, sets[c].test.clean_tau);
              ResultRow row;
              row.condition = config.conditions[c];
              row.dof = N;
              row.robot = robot;
              row.kernel = k;
              row.variant = v;
              row.rms = noisy.rms_all;
              row.pe = noisy.peak_all;
              row.rms_clean = clean.rms_all;
              row.pe_clean = clean.peak_all;
              for (const JointSpec& s : fo.joints) {
                row.sigma.push_back(s.kernel.sigma);
                if (k == KernelType::Mkl) {
                  row.sigma_rbfs.push_back(s.kernel.sigma_rbfs);
                  row.delta.push_back(s.kernel.delta);
                }
                row.lambda.push_back(s.lambda);
              }
              row.fit_seconds = cv_seconds + refit_seconds;
              row.predict_us_per_sample = 1e6 * predict_seconds / static_cast<double>(config.test);
              unit_rows.push_back(std::move(row));
            }
            const std::lock_guard<std::mutex> lock(mutex);
            inherited[{static_cast<int>(k), static_cast<int>(v)}] = inherited_sigmas(chosen, N);
            for (ResultRow& row : unit_rows) {
              done[key_of(row)] = true;
              rows.push_back(std::move(row));
            }
            // Keep results.csv complete after every unit: an interrupted run resumes from here.
            if (comm.rank() == 0) {
              std::vector<ResultRow> sorted = rows;
              std::sort(sorted.begin(), sorted.end(), [](const ResultRow& a, const ResultRow& b) { return key_of(a) < key_of(b); });
              write_results(sorted, results_path);
            }
            ++units;
            if (progress) progress(units, total, what);
          }
        };
        // With no more threads than variants (a small machine), the variants run
        // side by side, one thread each: the per-fold factorizations and CG
        // products at n <= 3333 use two cores at 70-95 % (docs/performance.md),
        // two single-threaded searches at ~100 %. The numbers are the same
        // either way (every computation is bitwise independent of the thread
        // count); the fit_seconds and predict_us_per_sample columns are then
        // single-thread times.
        const int lanes = variant_lanes(config);
        if (lanes > 1) {
          std::vector<std::exception_ptr> errors(config.variants.size());
  #pragma omp parallel for num_threads(lanes) schedule(static, 1)
          for (std::size_t i = 0; i < config.variants.size(); ++i) {
            // One thread per lane, whatever OMP_MAX_ACTIVE_LEVELS allows: the
            // library's regions inside see a team of one (a per-task setting).
            omp_set_num_threads(1);
            try {
              run_variant(config.variants[i]);
            } catch (...) {
              errors[i] = std::current_exception();
              failed = true;
            }
          }
          for (const std::exception_ptr& e : errors) {
            if (e) std::rethrow_exception(e);
          }
        } else {
          for (KernelVariant v : config.variants) run_variant(v);
        }
      }
    }
  } catch (...) {
    error = std::current_exception();
  }
  comm.check(error);
  if (comm.size() > 1) {  // every rank's new rows, in rank order
    std::vector<double> fresh;
    for (std::size_t i = before; i < rows.size(); ++i) append_row(fresh, rows[i]);
    rows.resize(before);
    const std::vector<double> all = comm.gather(fresh.data(), fresh.size());
    for (std::size_t at = 0; at < all.size();) rows.push_back(row_from(all, at));
  }
  std::sort(rows.begin(), rows.end(), [](const ResultRow& a, const ResultRow& b) { return key_of(a) < key_of(b); });
  comm.run([&] {
    if (comm.rank() != 0) return;
    write_results(rows, results_path);
    write_summaries(rows, out_dir);
  });
  return rows;
}

}  // namespace dynkern
