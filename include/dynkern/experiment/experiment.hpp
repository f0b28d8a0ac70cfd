#pragma once
/// \file
/// The paper's experiment (SPEC §5): random robots of N = 1 … 7 joints,
/// i.i.d. uniform train and test states, two conditions (ideal; friction +
/// noise), four kernels each cross-validated, fitted and tested. Results are
/// written to a directory and an interrupted run resumes where it stopped.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/selection/cv.hpp"

namespace dynkern {

/// The two conditions of the paper: Fig. 1 and Fig. 2.
enum class Condition {
  Ideal,          ///< rigid-body torques only
  FrictionNoise,  ///< plus viscous and Coulomb friction and Gaussian noise (sd 0.05, normalised)
};
/// "ideal" or "friction-noise".
const char* to_string(Condition c);
Condition parse_condition(const std::string& name);

/// Which kernels the experiment compares.
enum class KernelVariant {
  Paper,      ///< the kernels as the paper defines them
  Invariant,  ///< the same kernels ignoring q₁ (`--ignore-q 1`; gravity ∥ joint 1's axis)
};
/// "paper" or "invariant".
const char* to_string(KernelVariant v);
KernelVariant parse_variant(const std::string& name);

/// What to run.
struct ExperimentConfig {
  std::vector<int> dofs = {1, 2, 3, 4, 5};
  int robots = 3;                 ///< random robots per DOF
  Index train = 2000;             ///< training samples per robot
  Index test = 2000;              ///< test samples per robot
  std::vector<Condition> conditions = {Condition::Ideal, Condition::FrictionNoise};
  std::vector<KernelType> kernels = {KernelType::Pol, KernelType::Rbf, KernelType::Rbfs, KernelType::Mkl};
  std::vector<KernelVariant> variants = {KernelVariant::Paper, KernelVariant::Invariant};
  std::uint64_t seed = 1;         ///< everything (robots, states, noise, folds) derives from it
  int folds = 3;
  double noise = 0.05;            ///< noise sd on normalised torques (friction-noise condition)
  /// Grids of the cross-validation per kernel; empty members take the
  /// defaults of `CvGrid::defaults`.
  std::vector<CvGrid> grids = std::vector<CvGrid>(4);

  /// "quick" (N = 1…5, 3 robots, 2000/2000) or "paper" (N = 1…7, 5 robots,
  /// 5000/5000); throws `InvalidArgument` for another name.
  static ExperimentConfig preset(const std::string& name);
  /// Throws `InvalidArgument` naming the first invalid field.
  void validate() const;
  /// A stable text form (JSON) of everything that determines the results.
  std::string describe() const;
};

/// One row of results.csv: a condition × dof × robot × kernel × variant.
struct ResultRow {
  Condition condition = Condition::Ideal;
  int dof = 0;
  int robot = 0;
  KernelType kernel = KernelType::Pol;
  KernelVariant variant = KernelVariant::Paper;
  double rms = 0, pe = 0;              ///< against the test targets of the condition (noisy for friction-noise)
  double rms_clean = 0, pe_clean = 0;  ///< against the noise-free test targets
  std::vector<double> sigma, sigma_rbfs, delta, lambda;  ///< chosen per joint
  double fit_seconds = 0;              ///< cross-validation (shared by the conditions) + refit; wall time, see run_experiment
  double predict_us_per_sample = 0;    ///< batch prediction of the test set / test samples
};

/// The columns of results.csv, in order.
std::vector<std::string> result_columns();

/// Progress: (units done, units in all, a short description of the unit).
/// With side-by-side variants (`run_experiment`) it may be called from a
/// worker thread, never by two threads at once; a slow callback delays the
/// other variant.
using ExperimentProgress = std::function<void(int done, int total, const std::string& what)>;

/// Runs the experiment into `out_dir` (created if needed): results.csv
/// (rewritten atomically after each unit), summary.csv, summary.md and
/// config.json. Rows already in results.csv are kept, not recomputed; a
/// directory holding results of another configuration is refused
/// (`InvalidArgument`). Returns all rows. With no more threads than variants
/// (`set_num_threads`), the variants run side by side, one thread each — the
/// rows are the same bit for bit, the timing columns are then single-thread
/// times, and the peak memory is about that of two cross-validations.
std::vector<ResultRow> run_experiment(const ExperimentConfig& config, const std::string& out_dir,
                                      const ExperimentProgress& progress = {});

/// `run_experiment` over the ranks of `comm` (docs/distributed.md): the
/// (N, robot) groups — each with all its kernels, variants and conditions,
/// which depend on each other (mkl inherits the σ of pol and rbfs) — are
/// dealt round-robin (group g to rank g mod P); every group's rows are the
/// bits a single process computes. Rank 0 writes the files: results.csv
/// after each of its own units and, at the end, with every rank's rows; an
/// interrupted distributed run therefore resumes from rank 0's units. The
/// rows returned are all of them, on every rank. Collective; errors agreed.
std::vector<ResultRow> run_experiment(const distributed::Communicator& comm, const ExperimentConfig& config,
                                      const std::string& out_dir, const ExperimentProgress& progress = {});

/// Reads the rows of a results.csv (throws `DataError` when malformed).
std::vector<ResultRow> read_results(const std::string& path);
/// Writes summary.csv and summary.md for `rows` into `out_dir`.
void write_summaries(const std::vector<ResultRow>& rows, const std::string& out_dir);

}  // namespace dynkern
