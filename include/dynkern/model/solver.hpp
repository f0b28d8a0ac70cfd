#pragma once
/// \file
/// The solver strategies behind `fit_model` and the cross-validation driver.
///
/// Each solver (exact, Nyström, random features, sparse + low-rank) is one
/// class with the same small interface — fit one part, and the
/// cross-validation errors of a kernel configuration over folds × λ (× the
/// solver's own axis: the taper radius) — created in one place,
/// `make_solver` (Ceres' `LinearSolver::Create` is the model). What a part
/// does once fitted (predict, the real-time predictor, the file) belongs to
/// its kind (model/parts.hpp), not to the solver that made it: exact and
/// Nyström both make expansion parts. docs/design.md ("Models, parts and
/// solvers") has the picture; adding a solver is one file in
/// src/model/solvers/ and one line in the table of src/model/solver.cpp.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/types.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/model/parts.hpp"
#include "dynkern/solvers/exact.hpp"
#include "dynkern/solvers/lambda_path.hpp"
#include "dynkern/solvers/nystrom.hpp"
#include "dynkern/solvers/random_features.hpp"
#include "dynkern/solvers/sparse_lowrank.hpp"

namespace dynkern {

/// The solver `fit_model` and the CV driver use for every joint.
enum class SolverKind {
  Exact,           ///< exact KRR (solvers/exact.hpp), O(n²) memory
  Nystrom,         ///< Nyström KRR (solvers/nystrom.hpp): expansion over m centres
  RandomFeatures,  ///< random-feature ridge (solvers/random_features.hpp)
  SparseLowRank,   ///< Nyström plus a tapered sparse residual (solvers/sparse_lowrank.hpp)
};

/// "exact", "nystrom", "rff" or "sparse-lowrank".
const char* to_string(SolverKind solver);
/// Parses a solver name; throws `InvalidArgument` naming the accepted names.
SolverKind parse_solver_kind(std::string_view name);
/// The solver names, in `SolverKind` order ("exact, nystrom, rff, sparse-lowrank").
std::string solver_names();

/// The solver and its solver-wide settings (per-candidate values — λ, σ,
/// the taper radius — are arguments of the calls, never options). Only the
/// chosen solver's options are used and validated.
struct SolverOptions {
  SolverKind solver = SolverKind::Exact;
  ExactOptions exact;             ///< used when solver == Exact
  NystromOptions nystrom;         ///< used when solver == Nystrom
  RandomFeatureOptions features;  ///< used when solver == RandomFeatures
  SparseLowRankOptions sparse;    ///< used when solver == SparseLowRank
  /// Keep in every fitted part the factors its predictive variance needs
  /// (`PartVariance::factors`; sizes in docs/uncertainty.md: n² doubles per
  /// distinct λ for the exact solver, m² or D² for the low-rank ones). The
  /// signal variance s² is kept whatever this says. Sets the chosen solver's
  /// `keep_variance`.
  bool store_variance = false;

  /// Throws `InvalidArgument` naming the first invalid option of the chosen solver.
  void validate() const;
};

/// What fitting one exact part did.
struct ExactSummary {
  Index samples = 0;  ///< n: the expansion's centres
};
/// What fitting one Nyström part did.
struct NystromSummary {
  Index centres = 0;      ///< m
  double jitter = 0.0;    ///< ε added to K_mm (0 when none was needed)
  NystromFormulation formulation = NystromFormulation::Whitened;  ///< as used (Auto resolved)
  double condition_estimate = 0.0;  ///< of K_mm + εI when Auto chose (0 otherwise)
};
/// What fitting one random-feature part did.
struct FeatureSummary {
  Index features = 0;  ///< D
};
/// What fitting one sparse + low-rank part did.
struct SparseLowRankSummary {
  double taper_radius = 0.0;
  double jitter = 0.0;       ///< ε added to K_mm
  SparseLowRankStats stats;  ///< sizes, memory, time per phase
};

/// One part's fit, for reports: which joints, which kernel, and what its
/// solver did (one record type per solver).
struct PartSummary {
  std::vector<int> joints;  ///< 0-based
  std::string kernel;       ///< `Kernel::describe()` of the fitted kernel
  std::variant<ExactSummary, NystromSummary, FeatureSummary, SparseLowRankSummary> details;

  /// Centres (exact: n; Nyström and sparse + low-rank: m) or features (D).
  Index rank() const;
  /// The jitter ε added to K_mm (0 for the exact and random-feature solvers).
  double jitter() const;
  /// Human-readable lines: the first says what the solver did ("Nyström KRR,
  /// 1000 uniform centres, jitter 0, normal formulation (cond(K_mm) ~ 4.3e3)");
  /// sparse + low-rank adds its sizes, memory and time per phase.
  std::vector<std::string> describe() const;
};

/// One group of joints to fit: the fitted kernel (mkl: with the trace scale
/// of these inputs), its features of the (scaled) inputs, the targets of the
/// group, their λ, and the solver's own per-candidate value (the taper
/// radius of sparse + low-rank; 0 for the others).
struct PartProblem {
  const Kernel& kernel;
  const PointSet& points;     ///< kernel.prepare(X)
  MatrixCRef X;               ///< n × 3N inputs as the kernel sees them
  MatrixCRef Y;               ///< n × k targets
  const std::vector<int>& joints;      ///< the k 0-based joints
  const std::vector<double>& lambda;   ///< k values
  double taper_radius = 0.0;
  /// Distributed fits (docs/distributed.md): this rank's rows of the
  /// training set, of which `points`, `X` and `Y` are this rank's; null = all
  /// rows here. The fit is collective over rows->comm and its part the same
  /// on every rank.
  const distributed::Partition* rows = nullptr;
};

/// Outcome of one part's fit: a part and its summary, or a failure status.
struct PartFit {
  Status status = Status::NotComputed;
  std::string message;  ///< what went wrong and what to do, when not successful
  std::optional<ModelPart> part;
  std::optional<PartSummary> summary;  ///< also when the fit failed late (sparse + low-rank stats)
};

/// What a cross-validation run shares over its candidates: the inputs as the
/// kernels see them, the targets, the fold of each sample, the λ grid, the
/// solver's axis (taper radii; {0} for solvers without one) and whether each
/// fold's training targets are centred.
struct CvData {
  MatrixCRef X;
  MatrixCRef Y;
  const std::vector<int>& folds;
  const std::vector<double>& lambdas;
  const std::vector<double>& radii;
  bool center_targets = false;
  LambdaPathOptions lambda_path;  ///< the exact solver's λ path
  /// Distributed CV (solvers whose `cv_distribution` is `Rows`): this rank's
  /// rows, of which X, Y and folds are this rank's; null = all rows here.
  const distributed::Partition* rows = nullptr;
};

/// How a solver's cross-validation runs over MPI ranks (docs/distributed.md).
enum class CvDistribution {
  Rows,        ///< every configuration collectively, each rank streaming its own rows (Nyström, random features)
  Candidates,  ///< every rank holds all rows; the configurations are shared out (exact: the matrix fits one process)
  None,        ///< one process only (sparse + low-rank)
};

/// The validation errors of one kernel configuration, in one unit for every
/// solver: mse[a](l, j) is the mean squared validation error of output j for
/// axis value a (taper radius; one entry for solvers without an axis) and
/// λ = lambdas[l], pooled over all validation samples (Σ_f Σ_{i ∈ f} e²ᵢ / n);
/// +inf where some fold's system failed.
struct CvErrors {
  Status status = Status::NotComputed;
  std::string message;  ///< when not successful: the whole configuration failed
  std::vector<Matrix> mse;
};

/// What a cross-validation run did, summed over its candidates (each solver
/// counts what it has; the rest stay 0).
struct CvStats {
  int factorizations = 0;  ///< dense (exact λ path) or sparse numeric factorizations
  int cg_solves = 0;       ///< exact: λ values solved by preconditioned CG
  int cg_iterations = 0;
  int cg_fallbacks = 0;
  int analyses = 0;        ///< sparse + low-rank: symbolic analyses
  int failures = 0;        ///< (candidate, fold) systems that failed
};

/// One cross-validation run of a solver: evaluates kernel configurations in
/// the driver's order (the exact solver keeps the Gram matrices of the last
/// σ values, so consecutive mkl configurations share them).
class CvSession {
 public:
  virtual ~CvSession() = default;
  /// The errors of `kernel` (fitted to all of X) with `points` = kernel.prepare(X).
  virtual CvErrors errors(const Kernel& kernel, const PointSet& points) = 0;
  /// What the run did so far.
  virtual const CvStats& stats() const = 0;
};

/// A solver strategy.
class Solver {
 public:
  virtual ~Solver() = default;
  virtual SolverKind kind() const = 0;
  /// Whether candidates carry a taper radius (the CV's solver-specific axis).
  virtual bool uses_taper_radius() const { return false; }
  /// How its cross-validation runs over MPI ranks; its fits take
  /// `PartProblem::rows` unless this is `None`.
  virtual CvDistribution cv_distribution() const { return CvDistribution::None; }
  /// The radii the CV searches when the grid gives none (prepared training points).
  virtual std::vector<double> default_taper_radii(const PointSet& points) const;
  /// Fits one part. Throws `InvalidArgument` for invalid sizes or values;
  /// numerical failure is the status.
  virtual PartFit fit(const PartProblem& problem) const = 0;
  /// Starts a cross-validation run over `data` (the references must outlive the session).
  virtual std::unique_ptr<CvSession> cross_validation(const CvData& data) const = 0;
  /// What to try when every candidate of an output failed.
  virtual std::string failure_hint() const = 0;
  /// The relative Frobenius error ‖K − K̃‖_F / ‖K‖_F of the approximate
  /// kernel K̃ of `part` (a part this solver fitted) on the rows of `sample`
  /// (inputs after the model's scaling): 0 for the exact solver; NaN when
  /// K_mm cannot be factorized. O(s²·d + s·m² + m³) (features: s²·D).
  virtual double kernel_error(const ModelPart& part, const MatrixCRef& sample) const = 0;
  /// The training residual (I − S)·Y of `part`, a part this solver fitted
  /// to `problem` (S its smoother: the part's predictions at the training
  /// inputs X are S·Y). The physics mean's joint solve needs it
  /// (docs/generalisation.md, "Back-fitted or fitted jointly"). By default
  /// Y minus the part's predictions at X; solvers whose part is the solution
  /// α of (K̃ + λI)α = Y (exact, sparse + low-rank) return λ·α, which has no
  /// cancellation at small λ.
  virtual Matrix training_residual(ModelPart part, const PartProblem& problem) const;
};

/// The solver of `options.solver` with its options (validated: throws
/// `InvalidArgument` naming the first invalid one).
std::unique_ptr<Solver> make_solver(const SolverOptions& options);

}  // namespace dynkern
