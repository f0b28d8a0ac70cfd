#pragma once
/// \file
/// k-fold cross-validation of the sparse + low-rank solver over grids of the
/// kernel parameter(s), the taper radius r and λ, each output choosing its
/// own combination (SPEC §3 applied to solvers/sparse_lowrank.hpp), and the
/// refit with the choices.
///
/// Cost per kernel-parameter value: one low-rank basis U and one residual
/// pattern at the largest radius (`sparse_lowrank_cv_errors`); per radius one
/// ordering of the whole pattern, restricted to every fold; per (radius,
/// fold) one symbolic analysis; per (radius, fold, λ) one numeric
/// factorization and the Woodbury solves.

#include <cstdint>
#include <functional>
#include <vector>

#include "dynkern/io/csv.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/selection/cv.hpp"
#include "dynkern/solvers/sparse_lowrank.hpp"

namespace dynkern {

/// Options of `cross_validate_sparse_lowrank`.
struct SparseLowRankCvOptions {
  KernelType kernel = KernelType::Rbfs;
  /// Joint selections tried (1-based joints whose angle is ignored), as in `CvOptions`.
  std::vector<std::vector<int>> ignore_q_options = {{}};
  /// σ (mkl: σ_pol, σ_rbfs, δ) and λ grids; empty ones take `CvGrid::defaults`.
  CvGrid grid;
  /// Taper radii r; empty: `taper_radii_for_neighbours(points, {16, 64, 256})`
  /// on the training features of the first joint selection.
  std::vector<double> taper_radii;
  int folds = 3;
  std::uint64_t seed = 0;  ///< fold partition seed
  /// Centre each fold's training targets (when the model standardises them).
  bool center_targets = false;
  /// Called after each kernel-parameter unit with (units done, units in all).
  std::function<void(int done, int total)> progress;
};

/// One grid point and its validation MSE per output (+inf where a fold failed).
struct SparseLowRankCvCandidate {
  KernelParams kernel;
  double taper_radius = 0.0;
  double lambda = 0.0;
  Vector mse;
};

/// The candidates, each output's choice and what the search did.
struct SparseLowRankCvResult {
  std::vector<SparseLowRankCvCandidate> candidates;
  std::vector<int> best;            ///< per output: index into `candidates`
  std::vector<int> folds;           ///< fold of each training sample
  CvGrid grid;                      ///< the kernel and λ grids searched (defaults filled in)
  std::vector<double> taper_radii;  ///< the radii searched
  int analyses = 0;                 ///< CHOLMOD symbolic analyses, summed
  int factorizations = 0;           ///< CHOLMOD numeric factorizations, summed
  int failures = 0;                 ///< (candidate, fold) systems that failed
  /// Per output: the chosen kernel parameters, λ and taper radius.
  std::vector<JointSpec> chosen() const;
};

/// Cross-validates the sparse + low-rank solver (`solver`: rank, centres,
/// smoothness, factorization; its taper radius is ignored) for the outputs Y
/// (n × k) on the inputs X (n × 3N, as the kernel sees them). The centres are
/// chosen once per kernel-parameter value on all of X. Throws
/// `InvalidArgument` for invalid options or data and `std::runtime_error`
/// when every candidate fails for some output.
SparseLowRankCvResult cross_validate_sparse_lowrank(const MatrixCRef& X, const MatrixCRef& Y,
                                                    const SparseLowRankCvOptions& options,
                                                    const SparseLowRankOptions& solver);

/// `cross_validate_sparse_lowrank` on the training set, then the refit of
/// every joint's choice with `fit_model` (`fit.solver` is set to
/// `SparseLowRank`; `fit.sparse` gives the rank, centres, smoothness;
/// `fit.joints` is ignored; its scaling flags apply to both steps). The CV
/// record goes into the model's `info_json`.
FitResult fit_model_sparse_lowrank_cv(const Dataset& train, const SparseLowRankCvOptions& cv, const FitOptions& fit,
                                      SparseLowRankCvResult* result = nullptr);

}  // namespace dynkern
