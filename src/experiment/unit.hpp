#pragma once
// One unit of the experiment: a kernel × variant on one robot's data —
// σ inheritance, cross-validation, refit per condition, result rows.

#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dynkern/experiment/experiment.hpp"
#include "dynkern/model/model.hpp"
#include "experiment/results_store.hpp"
#include "experiment/robot_data.hpp"

namespace dynkern::experiment_detail {

/// Counts finished units and hands them to the caller's progress callback,
/// one call at a time (the lock is inside).
class UnitCounter {
 public:
  UnitCounter(int total, const ExperimentProgress& progress) : total_(total), progress_(progress) {}
  /// `units` more are finished; `what` describes them.
  void finished(int units, const std::string& what) {
    const std::lock_guard<std::mutex> lock(mutex_);
    done_ += units;
    if (progress_) progress_(done_, total_, what);
  }

 private:
  std::mutex mutex_;
  int done_ = 0;
  const int total_;
  const ExperimentProgress& progress_;
};

/// The σ an mkl search without its own σ grids inherits (docs/results.md,
/// "Grids"): per condition, the σ most often chosen by the pol and by the
/// rbfs search of the same robot and variant. One per lane (a lane runs one
/// variant), so it needs no lock.
class SigmaInheritance {
 public:
  /// A search of `kernel` just run: its chosen σ per output (the conditions'
  /// joints one after the other, `dof` each).
  void record_search(KernelType kernel, const std::vector<double>& sigma_per_output, int dof);
  /// A unit finished before: its stored rows, one per condition in order.
  void record_rows(KernelType kernel, const std::vector<ResultRow>& rows);
  /// The distinct (σ_pol, σ_rbfs) pairs of the conditions, in order; empty
  /// unless both searches are recorded for the same number of conditions.
  std::vector<std::pair<double, double>> mkl_pairs() const;

 private:
  std::map<KernelType, std::vector<double>> sigma_;  // per kernel, one σ per condition
};

/// The parameters chosen for one output (joint of a condition).
struct ChosenJoint {
  double sigma = 0, sigma_rbfs = 0, delta = 0, lambda = 0;
};

/// What `fit_unit` returns.
struct UnitFit {
  std::vector<ChosenJoint> chosen;           ///< per output of `RobotData::Y`
  double cv_seconds = 0;                     ///< the cross-validation, wall time
  std::vector<std::optional<Model>> models;  ///< per condition: the refit, where asked for
  std::vector<double> refit_seconds;         ///< per condition
};

/// The unit's calls into the fit / cross-validation API, all of them: one
/// cross-validation of `kernel` (variant: which angles it ignores) over the
/// configured grid — mkl without σ grids: over `inherited_pairs` — on the
/// stacked targets of every condition, then the refit of each condition in
/// `needed` with its joints' choices. Throws std::runtime_error naming `what`
/// when a refit fails.
UnitFit fit_unit(const ExperimentConfig& config, const RobotData& data, KernelType kernel, KernelVariant variant,
                 const std::vector<std::pair<double, double>>& inherited_pairs, const std::vector<bool>& needed,
                 const std::string& what);

/// Where a unit's rows go and who hears of it: shared by the lanes.
struct UnitSinks {
  ResultsStore& store;
  UnitCounter& counter;
};

/// Runs unit (kernel, variant) on `data`: a unit whose rows are all stored
/// only passes its σ to `inherited`; else the conditions missing a row are
/// refitted, tested and stored, and the unit counted.
void run_unit(const ExperimentConfig& config, const RobotData& data, KernelType kernel, KernelVariant variant,
              SigmaInheritance& inherited, const UnitSinks& sinks);

}  // namespace dynkern::experiment_detail
