#pragma once
/// \file
/// k-fold cross-validation over grids of kernel parameters, the solver's own
/// axis (the taper radius of sparse + low-rank) and λ (SPEC §3, paper §IV),
/// each output choosing its own combination — one driver for every solver.
///
/// The driver enumerates the kernel configurations (everything but λ) in a
/// fixed order and hands each to the solver's cross-validation session
/// (model/solver.hpp), which returns the validation errors of all folds × λ
/// (× radius) in one unit, the pooled mean squared error per output; the
/// chosen candidate of an output is the argmin over all of them.
///
/// Cost: exact — one Gram matrix per kernel-parameter value on the whole
/// training set (each fold's matrices are sub-blocks of it; mkl reuses the
/// pol and rbfs Gram matrices for every δ), and per (parameters, fold) a λ
/// path (`solve_lambda_path`); Nyström and random features — one pass over
/// the data per configuration for all folds and λ; sparse + low-rank — one
/// basis and residual pattern per configuration, one ordering per radius,
/// one factorization per (radius, fold, λ).

#include "dynkern/core/progress.hpp"
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "dynkern/io/csv.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/solver.hpp"
#include "dynkern/solvers/lambda_path.hpp"

namespace dynkern {

/// The default λ grid.
inline const std::vector<double> kDefaultLambdaGrid = {1e-10, 1e-7, 1e-5, 1e-3, 1e-1, 10.0};
/// pol's default σ grid.
inline const std::vector<double> kDefaultPolSigmaGrid = {0.25, 1.0, 4.0, 16.0};
/// rbf's and rbfs's default σ grid, as multiples of the median heuristic s.
inline const std::vector<double> kDefaultMedianMultiples = {0.5, 2.0, 8.0, 32.0};
/// mkl's default grids: σ_pol, σ_rbfs as multiples of s, δ.
inline const std::vector<double> kDefaultMklPolSigmaGrid = {1.0, 4.0};
inline const std::vector<double> kDefaultMklMedianMultiples = {2.0, 8.0};
inline const std::vector<double> kDefaultMklDeltaGrid = {0.1, 0.5, 0.9};
/// Neighbour counts whose radii make the sparse + low-rank default radius grid.
inline const std::vector<double> kDefaultTaperNeighbours = {16.0, 64.0, 256.0};

/// The grids searched. Empty grids take the documented defaults (`defaults`).
struct CvGrid {
  std::vector<double> sigma;       ///< pol's, rbf's or rbfs's σ; mkl's pol σ
  std::vector<double> sigma_rbfs;  ///< mkl's rbfs σ
  std::vector<double> delta;       ///< mkl's δ
  std::vector<double> lambda;      ///< ridge λ
  /// mkl only: explicit (σ_pol, σ_rbfs) pairs, searched instead of the
  /// product of `sigma` and `sigma_rbfs` when not empty.
  std::vector<std::pair<double, double>> sigma_pairs;
  /// Sparse + low-rank only: taper radii (empty: radii with about
  /// `kDefaultTaperNeighbours` points within, `taper_radii_for_neighbours`).
  std::vector<double> taper_radius;

  /// mkl's (σ_pol, σ_rbfs) combinations: `sigma_pairs`, or the product of
  /// `sigma` and `sigma_rbfs`, ordered by σ_pol (so a pol Gram serves
  /// consecutive pairs).
  std::vector<std::pair<double, double>> mkl_pairs() const;
  /// The kernel configurations (everything but λ) of the grid for one joint
  /// selection, in a fixed order: mkl's `mkl_pairs` × δ, else σ.
  /// `inputs` > 0: rbf on general inputs of that width (dof 0, no joints).
  std::vector<KernelParams> kernel_configs(KernelType type, int dof, const JointSelection& joints, int inputs = 0) const;

  /// Multiples of the median heuristic s that make the rbf/rbfs σ grid (mkl:
  /// the σ_rbfs grid) when that grid is empty, instead of the default
  /// multiples (`kDefaultMedianMultiples`; mkl `kDefaultMklMedianMultiples`).
  /// Empty = the defaults. Not for pol.
  std::vector<double> median_multiples;

  /// The default grids for `type` on the (prepared, scaled) training inputs
  /// X: see docs/guide.md "Cross-validation". The rbf/rbfs σ grid is a set
  /// of multiples of the median heuristic s = median ‖φ(x) − φ(x')‖²/2 over
  /// a fixed, seeded subsample of pairs. A selection with dof 0 means general
  /// inputs (rbf on all columns of X).
  static CvGrid defaults(KernelType type, const MatrixCRef& X, const JointSelection& joints);
  /// Fills the empty grids of `*this` from `defaults` (the rbf/rbfs σ or mkl
  /// σ_rbfs grid from `median_multiples` when that is given).
  CvGrid with_defaults(KernelType type, const MatrixCRef& X, const JointSelection& joints) const;
  /// As above for inputs spread over ranks (`X`: this rank's rows of
  /// `rows`): the median heuristic's sample rows are gathered from their
  /// ranks, so the grids are those of the whole set, on every rank. Collective.
  CvGrid with_defaults(KernelType type, const distributed::Partition& rows, const MatrixCRef& X,
                       const JointSelection& joints) const;
  /// Checks the values of the grids that are given (empty ones take the
  /// defaults): σ finite > 0, λ finite ≥ 0, δ in [0, 1], radii finite > 0,
  /// `median_multiples` finite > 0 and not with pol, and no grid whose
  /// default it would replace given twice (`median_multiples` with the grid
  /// it makes). Throws `InvalidArgument` naming the grid.
  void validate(KernelType type) const;
};

/// How the samples are dealt into folds.
enum class CvSplit {
  /// Contiguous when the rows look like a time series (consecutive rows much
  /// closer than random pairs: `detect_sequential_rows`), random otherwise.
  Auto,
  /// `kfold_assignment`: a seeded random permutation dealt round-robin.
  Random,
  /// K blocks of consecutive rows in file order (`contiguous_folds`): the
  /// validation fold is never interleaved with training rows, so a fold
  /// measures extrapolation along the trajectory rather than interpolation
  /// between neighbouring samples.
  Contiguous,
};

/// "auto", "random" or "contiguous".
const char* to_string(CvSplit split);
/// Parses a split name; throws `InvalidArgument` naming the accepted names.
CvSplit parse_cv_split(std::string_view name);

/// Consecutive rows count as a time series when the median squared distance
/// between consecutive rows is below this fraction of the median between
/// random pairs (both on per-column standardised inputs).
inline constexpr double kSequentialRowsRatio = 0.1;

/// The evidence `CvSplit::Auto` decides on.
struct SequenceTest {
  double consecutive = 0.0;  ///< median squared distance of consecutive rows
  double random = 0.0;       ///< median squared distance of random pairs (fixed seed)
  double ratio = 1.0;        ///< consecutive / random
  bool sequential = false;   ///< ratio < kSequentialRowsRatio
};

/// Whether the rows of X (n × d) look like a time series: squared distances
/// between consecutive rows against those between up to 4096 random pairs
/// (a fixed seed), every column divided by its standard deviation (constant
/// columns left out). O(n·d).
SequenceTest detect_sequential_rows(const MatrixCRef& X);
/// As above for rows spread over ranks (`X`: this rank's rows of `rows`): the
/// column scales from sums over the ranks, the consecutive pairs across rank
/// boundaries included, both medians exact (the consecutive one found by
/// bisection over the ranks' counts, the random pairs' rows gathered). The
/// same test as on one process up to the order of the column sums. Collective.
SequenceTest detect_sequential_rows(const distributed::Partition& rows, const MatrixCRef& X);

/// Options of `cross_validate` (solver-wide CV settings; the solver and its
/// options come separately, as a `Solver`).
struct CvOptions {
  KernelType kernel = KernelType::Rbfs;
  /// General data (SPEC §9): X is n × d of any meaning and the kernel rbf on
  /// all its columns (no joint selections); false: the robot layout (3N).
  /// `fit_model_cv` sets it from the data set.
  bool general_inputs = false;
  /// The joint selections tried, each a list of 1-based joints whose angle
  /// the kernel ignores; every output picks the best over all of them.
  /// Default: one selection, all angles used. `--ignore-q auto` is {{}, {1}}.
  std::vector<std::vector<int>> ignore_q_options = {{}};
  CvGrid grid;
  int folds = 3;
  std::uint64_t seed = 0;     ///< fold partition seed (random split)
  CvSplit split = CvSplit::Auto;
  /// `cross_validate` only: centre each fold's training targets (the fitted
  /// model then has standardised targets; scaling by the standard deviation
  /// does not change which parameters win, so only the centring is applied
  /// per fold). `fit_model_cv` centres exactly when the fit standardises its
  /// targets (this flag may then be left false; set without
  /// standardisation it is refused).
  bool center_targets = false;
  /// The exact solver's λ path.
  LambdaPathOptions lambda_path;
  /// Called after each kernel configuration with (folds done, folds in all):
  /// configurations × folds units.
  ProgressCallback progress;
};

/// One grid point and its mean squared validation error per output
/// (pooled over all validation samples). +inf where some fold failed
/// (its system not numerically positive definite).
struct CvCandidate {
  KernelParams kernel;
  double lambda = 0.0;
  double taper_radius = 0.0;  ///< sparse + low-rank; 0 for the other solvers
  Vector mse;
};

struct CvResult {
  std::vector<CvCandidate> candidates;
  std::vector<int> best;   ///< per output: index into `candidates`
  std::vector<int> folds;  ///< fold of each training sample
  CvGrid grid;             ///< the grids searched (defaults and radii filled in)
  CvSplit split = CvSplit::Random;  ///< the split used (Auto resolved)
  std::string split_reason;         ///< why (Auto: the sequence test's numbers)
  SolverKind solver = SolverKind::Exact;
  CvStats stats;           ///< what the solver's systems did, summed
  /// Per output: the chosen kernel parameters, λ and taper radius.
  std::vector<JointSpec> chosen() const;
};

/// Cross-validates the kernel family `options.kernel` with `solver` for the
/// outputs Y (n × k) on the inputs X (n × 3N, as the kernel will see them:
/// already scaled if the model scales inputs). Throws `InvalidArgument` for
/// invalid options or data (also targets whose squares overflow), and
/// `std::runtime_error` naming the output and the cause when every candidate
/// fails for some output.
CvResult cross_validate(const MatrixCRef& X, const MatrixCRef& Y, const CvOptions& options, const Solver& solver);
/// The same with the exact solver (default options).
CvResult cross_validate(const MatrixCRef& X, const MatrixCRef& Y, const CvOptions& options);
/// `cross_validate` over MPI ranks (`X`, `Y`: this rank's rows of `rows`),
/// by the solver's `cv_distribution`: Nyström and random features evaluate
/// every configuration collectively on the ranks' own rows (one sum per
/// configuration); exact KRR gathers the whole training set on every rank
/// (its Gram matrix must fit one process) and shares the configurations out
/// over the ranks, round-robin; sparse + low-rank is refused. The result is
/// the same on every rank; `folds` holds this rank's rows' folds (Rows) or
/// all of them (Candidates). Collective; errors agreed (docs/distributed.md).
CvResult cross_validate(const distributed::Partition& rows, const MatrixCRef& X, const MatrixCRef& Y,
                        const CvOptions& options, const Solver& solver);

/// The folds of `options.split` for the rows of X: the assignment, the split
/// used and why.
struct FoldLayout {
  std::vector<int> folds;
  CvSplit split = CvSplit::Random;
  std::string reason;
};
FoldLayout make_folds(const MatrixCRef& X, const CvOptions& options);
/// As above for rows spread over ranks: the folds of the whole set (the same
/// as on one process, the sequence test aside: see `detect_sequential_rows`),
/// this rank's rows' part of them. Collective.
FoldLayout make_folds(const distributed::Partition& rows, const MatrixCRef& X, const CvOptions& options);

/// `cross_validate` on the training set (inputs preprocessed once by `fit`'s
/// scaling flags; folds centred when `fit.standardize_targets`) followed by
/// the refit of the chosen parameters on all of it with the same
/// preprocessing, each joint with its own choice. The solver and its options
/// are `fit`'s; `fit.joints` must be empty (the CV chooses them). The CV
/// record goes into the model's `info_json`.
FitResult fit_model_cv(const Dataset& train, const CvOptions& cv, const FitOptions& fit, CvResult* result = nullptr);

/// `fit_model_cv` on a training set spread over MPI ranks (`train`: this
/// rank's rows): `preprocess` over the ranks, the distributed
/// `cross_validate`, the distributed refit. Collective; the model and the
/// result are the same on every rank (docs/distributed.md).
FitResult fit_model_cv(const distributed::LocalDataset& train, const CvOptions& cv, const FitOptions& fit,
                       CvResult* result = nullptr);

}  // namespace dynkern
