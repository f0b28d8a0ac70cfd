#pragma once
/// \file
/// The umbrella header: the whole public API of dynkern in one include.
///
///     #include <dynkern/dynkern.hpp>
///
/// and link `dynkern::dynkern` (CMake: `find_package(dynkern REQUIRED)`).
/// docs/api.md describes the API area by area. Including the individual
/// headers instead (e.g. <dynkern/model/predictor.hpp>) compiles faster.

#include "dynkern/version.hpp"

// core: errors and Status, limits, Eigen aliases, random numbers, memory, threads, metrics
#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"
#include "dynkern/core/metrics.hpp"
#include "dynkern/core/progress.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/core/resources.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/core/types.hpp"

// io: data-set CSV files, atomic file output, output paths and file identities
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/io/duplicates.hpp"
#include "dynkern/io/paths.hpp"

// kernels and the tile engine
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/kernels/mkl.hpp"
#include "dynkern/kernels/point_set.hpp"
#include "dynkern/kernels/pol.hpp"
#include "dynkern/kernels/rbf.hpp"
#include "dynkern/tiles/gram.hpp"

// solvers
#include "dynkern/solvers/centres.hpp"
#include "dynkern/solvers/cholesky.hpp"
#include "dynkern/solvers/exact.hpp"
#include "dynkern/solvers/lambda_path.hpp"
#include "dynkern/solvers/neighbours.hpp"
#include "dynkern/solvers/nystrom.hpp"
#include "dynkern/solvers/random_features.hpp"
#include "dynkern/solvers/sparse_lowrank.hpp"
#include "dynkern/solvers/taper.hpp"
#include "dynkern/solvers/variance.hpp"

// model selection
#include "dynkern/selection/cv.hpp"
#include "dynkern/selection/folds.hpp"
#include "dynkern/selection/invariance.hpp"
#include "dynkern/selection/sparse_lowrank_cv.hpp"

// models: fitting, files, real-time prediction
#include "dynkern/model/fit.hpp"
#include "dynkern/model/mean.hpp"
#include "dynkern/model/model.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/model/parts.hpp"
#include "dynkern/model/predictor.hpp"
#include "dynkern/model/scaling.hpp"
#include "dynkern/model/solver.hpp"

// the robot simulator
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/range.hpp"
#include "dynkern/robot/regressor.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot.hpp"
#include "dynkern/robot/robot_file.hpp"
#include "dynkern/robot/robot_json.hpp"
#include "dynkern/robot/robot_urdf.hpp"
#include "dynkern/robot/sampling.hpp"

// parametric identification: base parameters, least squares, the
// physically consistent fit
#include "dynkern/identification/base_parameters.hpp"
#include "dynkern/identification/identify.hpp"
#include "dynkern/identification/least_squares.hpp"
#include "dynkern/identification/mean_settings.hpp"
#include "dynkern/identification/normal_equations.hpp"
#include "dynkern/identification/parameter_fit.hpp"
#include "dynkern/identification/parameters.hpp"

// the paper's experiment
#include "dynkern/experiment/experiment.hpp"

// distributed runs (MPI-free API; docs/distributed.md)
#include "dynkern/distributed/communicator.hpp"
#include "dynkern/distributed/data.hpp"
#include "dynkern/distributed/metrics.hpp"
