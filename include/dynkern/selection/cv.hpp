#pragma once
/// \file
/// k-fold cross-validation over grids of kernel parameters, λ and δ (SPEC §3,
/// paper §IV), each output choosing its own combination.
///
/// Cost: one Gram matrix per kernel-parameter value on the whole training
/// set (each fold's matrices are sub-blocks of it; mkl reuses the pol and
/// rbfs Gram matrices for every δ), and per (parameters, fold) a λ path
/// (`solve_lambda_path`): one Cholesky factorization preconditioning CG at
/// the other λ values.

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "dynkern/io/csv.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/solvers/lambda_path.hpp"

namespace dynkern {

/// The grids searched. Empty grids take the documented defaults (`defaults`).
struct CvGrid {
  std::vector<double> sigma;       ///< pol's, rbf's or rbfs's σ; mkl's pol σ
  std::vector<double> sigma_rbfs;  ///< mkl's rbfs σ
  std::vector<double> delta;       ///< mkl's δ
  std::vector<double> lambda;      ///< ridge λ
  /// mkl only: explicit (σ_pol, σ_rbfs) pairs, searched instead of the
  /// product of `sigma` and `sigma_rbfs` when not empty.
  std::vector<std::pair<double, double>> sigma_pairs;

  /// mkl's (σ_pol, σ_rbfs) combinations: `sigma_pairs`, or the product of
  /// `sigma` and `sigma_rbfs`, ordered by σ_pol (so a pol Gram serves
  /// consecutive pairs).
  std::vector<std::pair<double, double>> mkl_pairs() const;
  /// The kernel configurations (everything but λ) of the grid for one joint
  /// selection, in a fixed order: mkl's `mkl_pairs` × δ, else σ.
  std::vector<KernelParams> kernel_configs(KernelType type, int dof, const JointSelection& joints) const;

  /// Multiples of the median heuristic s that make the rbf/rbfs σ grid (mkl:
  /// the σ_rbfs grid) when that grid is empty, instead of the default
  /// multiples ({0.5, 2, 8, 32}; mkl {2, 8}). Empty = the defaults. Not for pol.
  std::vector<double> median_multiples;

  /// The default grids for `type` on the (prepared, scaled) training inputs
  /// X: see docs/guide.md "Cross-validation". The rbf/rbfs σ grid is a set
  /// of multiples of the median heuristic s = median ‖φ(x) − φ(x')‖²/2 over
  /// a fixed, seeded subsample of pairs.
  static CvGrid defaults(KernelType type, const MatrixCRef& X, const JointSelection& joints);
  /// Fills the empty grids of `*this` from `defaults` (the rbf/rbfs σ or mkl
  /// σ_rbfs grid from `median_multiples` when that is given).
  CvGrid with_defaults(KernelType type, const MatrixCRef& X, const JointSelection& joints) const;
  /// Throws `InvalidArgument` for an empty grid or a value out of range, and
  /// for `median_multiples` with pol or a multiple that is not finite > 0.
  void validate(KernelType type) const;
};

/// Options of `cross_validate`.
struct CvOptions {
  KernelType kernel = KernelType::Rbfs;
  /// The joint selections tried, each a list of 1-based joints whose angle
  /// the kernel ignores; every output picks the best over all of them.
  /// Default: one selection, all angles used. `--ignore-q auto` is {{}, {1}}.
  std::vector<std::vector<int>> ignore_q_options = {{}};
  CvGrid grid;
  int folds = 3;
  std::uint64_t seed = 0;     ///< fold partition seed
  /// Centre each fold's training targets (the fitted model then has
  /// standardised targets). Scaling by the standard deviation does not
  /// change which parameters win, so only the centring is applied per fold.
  bool center_targets = false;
  LambdaPathOptions lambda_path;
  TileOptions tiles;
  /// The solver whose validation error decides. Exact: the λ path above.
  /// Nystrom / RandomFeatures: `nystrom_cv_errors` / `random_feature_cv_errors`
  /// (all folds and λ from one pass over the data; centres or features drawn
  /// once on the whole training set; with `center_targets` the targets are
  /// centred by their overall mean).
  SolverKind solver = SolverKind::Exact;
  NystromOptions nystrom;
  RandomFeatureOptions features;
  /// Called after each (parameters, fold) unit with (units done, units in all).
  std::function<void(int done, int total)> progress;
};

/// One grid point and its mean squared validation error per output
/// (pooled over all validation samples). +inf where some fold failed
/// (K + λI not numerically positive definite).
struct CvCandidate {
  KernelParams kernel;
  double lambda = 0.0;
  Vector mse;
};

struct CvResult {
  std::vector<CvCandidate> candidates;
  std::vector<int> best;   ///< per output: index into `candidates`
  std::vector<int> folds;  ///< fold of each training sample
  CvGrid grid;             ///< the grids searched (defaults filled in)
  LambdaPathStats path;    ///< what the λ paths did, summed
  /// Per output: the chosen kernel parameters and λ.
  std::vector<JointSpec> chosen() const;
};

/// Cross-validates the kernel family `options.kernel` for the outputs Y
/// (n × k) on the inputs X (n × 3N, as the kernel will see them: already
/// scaled if the model scales inputs). Throws `InvalidArgument` for invalid
/// options or data, and `std::runtime_error` when every candidate fails for
/// some output.
CvResult cross_validate(const MatrixCRef& X, const MatrixCRef& Y, const CvOptions& options);

/// `cross_validate` on the training set followed by the refit of the chosen
/// parameters on all of it (`fit_model`), each joint with its own choice.
/// `fit.joints` is ignored (filled from the CV); its scaling flags apply to
/// both steps. The CV record goes into the model's `info_json`.
FitResult fit_model_cv(const Dataset& train, const CvOptions& cv, const FitOptions& fit, CvResult* result = nullptr);

}  // namespace dynkern
