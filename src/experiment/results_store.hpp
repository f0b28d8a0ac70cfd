#pragma once
// The experiment's results store: results.csv and config.json in the output
// directory, the rows they hold, and the lock that guards them. Side-by-side
// variants (lanes.hpp) share one store; every member function takes the lock,
// so no caller needs to know a locking rule.

#include <mutex>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "dynkern/experiment/experiment.hpp"

namespace dynkern::experiment_detail {

/// A row's identity: (condition, dof, robot, kernel, variant), ordered as results.csv is sorted.
using RowKey = std::tuple<int, int, int, int, int>;
RowKey row_key(Condition condition, int dof, int robot, KernelType kernel, KernelVariant variant);
RowKey key_of(const ResultRow& row);

/// `v` at %.17g: the exact bits read back (results.csv, summary.csv).
std::string exact_number(double v);

/// Writes `rows` as results.csv (`result_columns`; σ, λ … lists `;`-separated,
/// every number at %.17g so a resumed run reads back the same bits), atomically.
void write_results(const std::vector<ResultRow>& rows, const std::string& path);

class ResultsStore {
 public:
  /// Opens `out_dir` (created if needed) for the configuration `identity`
  /// (`ExperimentConfig::describe`): with a results.csv there, its rows are
  /// the finished ones, and a config.json of another identity is refused
  /// (`InvalidArgument`); else config.json is written. A store that is no
  /// `writer` (the ranks but 0 of a distributed run) only reads: it creates
  /// and writes nothing.
  ResultsStore(const std::string& identity, const std::string& out_dir, bool writer = true);

  /// Whether a row with this key is stored.
  bool has(const RowKey& key) const;
  /// The stored rows with this key (one, unless results.csv was edited by hand).
  std::vector<ResultRow> find(const RowKey& key) const;
  /// Stores `rows` and rewrites results.csv sorted by key, so that an
  /// interrupted run resumes from here.
  void add(std::vector<ResultRow> rows);
  /// Rewrites results.csv sorted by key and returns the rows in that order.
  std::vector<ResultRow> finish();
  /// The rows stored by `add` since the store was opened, in that order.
  std::vector<ResultRow> added() const;

 private:
  void write_locked();

  mutable std::mutex mutex_;
  std::string results_path_;
  bool writer_;
  std::vector<ResultRow> rows_;
  std::vector<ResultRow> added_;
  std::set<RowKey> keys_;
};

}  // namespace dynkern::experiment_detail
