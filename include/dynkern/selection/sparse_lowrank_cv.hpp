#pragma once
/// \file
/// Deprecated: the sparse + low-rank solver is cross-validated by the one CV
/// driver (selection/cv.hpp) like every solver — `cross_validate(X, Y, cv,
/// *make_solver(options))` with the taper radii in `CvGrid::taper_radius`,
/// or `fit_model_cv(train, cv, fit)` with `fit.solver =
/// SolverKind::SparseLowRank`. These spellings remain as thin wrappers for
/// one release (CHANGELOG.md).

#include "dynkern/core/progress.hpp"
#include <cstdint>
#include <functional>
#include <vector>

#include "dynkern/selection/cv.hpp"

namespace dynkern {

/// Deprecated: `CvOptions` with `grid.taper_radius`.
struct [[deprecated("use CvOptions (taper radii in grid.taper_radius)")]] SparseLowRankCvOptions {
  KernelType kernel = KernelType::Rbfs;
  std::vector<std::vector<int>> ignore_q_options = {{}};
  CvGrid grid;
  std::vector<double> taper_radii;  ///< becomes `grid.taper_radius`
  int folds = 3;
  std::uint64_t seed = 0;
  bool center_targets = false;
  ProgressCallback progress;
};

/// Deprecated: the candidates are `CvCandidate`s (with `taper_radius`).
using SparseLowRankCvCandidate [[deprecated("use CvCandidate")]] = CvCandidate;
/// Deprecated: the result is a `CvResult` (radii in `grid.taper_radius`, counters in `stats`).
using SparseLowRankCvResult [[deprecated("use CvResult")]] = CvResult;

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
/// Deprecated: `cross_validate(X, Y, cv, *make_solver(options))`.
[[deprecated("use cross_validate with a sparse-lowrank Solver")]] CvResult cross_validate_sparse_lowrank(
    const MatrixCRef& X, const MatrixCRef& Y, const SparseLowRankCvOptions& options, const SparseLowRankOptions& solver);
/// Deprecated: `fit_model_cv` with `fit.solver = SolverKind::SparseLowRank`.
[[deprecated("use fit_model_cv with fit.solver = SolverKind::SparseLowRank")]] FitResult fit_model_sparse_lowrank_cv(
    const Dataset& train, const SparseLowRankCvOptions& cv, const FitOptions& fit, CvResult* result = nullptr);
#pragma GCC diagnostic pop

}  // namespace dynkern
