// The deprecated sparse + low-rank CV spellings, as thin wrappers of the one
// CV driver (selection/sparse_lowrank_cv.hpp).
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include "dynkern/selection/sparse_lowrank_cv.hpp"

namespace dynkern {

namespace {
CvOptions as_cv_options(const SparseLowRankCvOptions& o) {
  CvOptions cv;
  cv.kernel = o.kernel;
  cv.ignore_q_options = o.ignore_q_options;
  cv.grid = o.grid;
  cv.grid.taper_radius = o.taper_radii;
  cv.folds = o.folds;
  cv.seed = o.seed;
  cv.split = CvSplit::Random;  // what these spellings always did
  cv.center_targets = o.center_targets;
  cv.progress = o.progress;
  return cv;
}
}  // namespace

CvResult cross_validate_sparse_lowrank(const MatrixCRef& X, const MatrixCRef& Y, const SparseLowRankCvOptions& options,
                                       const SparseLowRankOptions& solver) {
  SolverOptions s;
  s.solver = SolverKind::SparseLowRank;
  s.sparse = solver;
  return cross_validate(X, Y, as_cv_options(options), *make_solver(s));
}

FitResult fit_model_sparse_lowrank_cv(const Dataset& train, const SparseLowRankCvOptions& cv, const FitOptions& fit,
                                      CvResult* result) {
  FitOptions f = fit;
  f.solver = SolverKind::SparseLowRank;
  f.joints.clear();
  CvOptions o = as_cv_options(cv);
  o.center_targets = false;  // fit_model_cv centres when the fit standardises
  return fit_model_cv(train, o, f, result);
}

}  // namespace dynkern
