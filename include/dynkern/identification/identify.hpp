#pragma once
/// \file
/// Identification of a robot's parameters from a data set (the library side
/// of `dynkern identify`, docs/identification.md): the regressor of the
/// robot's kinematics accumulated into normal equations block by block, the
/// base parameters of its structure, and `fit_parameters`.

#include <cstdint>
#include <string>
#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/identification/base_parameters.hpp"
#include "dynkern/identification/normal_equations.hpp"
#include "dynkern/identification/parameter_fit.hpp"
#include "dynkern/identification/parameters.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/robot/regressor.hpp"
#include "dynkern/robot/robot.hpp"

namespace dynkern {

/// The normal equations of the full 13N-column regressor of `robot` over the
/// rows of `x` (n × 3N: q, q̇, q̈) and `tau` (n × N), split into `blocks`
/// contiguous row ranges of near-equal size (1 ≤ blocks ≤ n; block k holds
/// rows ⌊k·n/blocks⌋ … ⌊(k+1)·n/blocks⌋ − 1), one `NormalEquations` each —
/// the folds of a cross-validation on time series. The regressor is
/// evaluated for 256 samples at a time and never stored for the whole data
/// set; work is parallel (OpenMP) over fixed chunks of 4096 rows whose sums
/// are added in chunk order, so the result is bitwise the same at every
/// thread count. Throws `InvalidArgument` for mismatched sizes, non-finite
/// values or an invalid `blocks`. O(n·N·p²) time (p = 13N; only each joint's
/// non-zero columns are multiplied), O(max(32, blocks)·N·p²) memory for the
/// chunks' sums.
std::vector<NormalEquations> accumulate_normal_equations(const RobotModel& robot, const MatrixCRef& x,
                                                         const MatrixCRef& tau, const RegressorOptions& regressor = {},
                                                         int blocks = 1);

/// Options of `robot_base_parameters`.
struct RobotBaseOptions {
  BaseParameterOptions qr;      ///< rank tolerance
  Index states = 0;             ///< random states stacked (0: max(64, 4·p / N))
  std::uint64_t seed = 1;       ///< their seed
  RegressorOptions regressor;   ///< Coulomb smoothing of the regressor
};

/// The base parameters of the columns `columns` (indices into the 13N
/// layout, e.g. `MeanTerms::columns`) of the robot's regressor, found on
/// random states (uniform over `joint_sampling(robot)`: q within each
/// joint's limits where it has them), so that they describe the structure,
/// not a data set. The result's indices
/// refer to positions in `columns`. Deterministic for a seed. O(states·N·p²).
BaseParameters robot_base_parameters(const RobotModel& robot, const std::vector<Index>& columns,
                                     const RobotBaseOptions& options = {});

/// `--mean-prior`: regularisation towards nominal parameters.
enum class MeanPrior {
  None,     ///< no prior: ridge (if any) towards 0, completion closest to 0
  Nominal,  ///< the robot file's own parameters: ridge towards them (weight by CV), completion closest to them
};

/// Options of `identify`.
struct IdentifyOptions {
  MeanTerms terms;                          ///< `--mean-terms`
  MeanConsistency consistency = MeanConsistency::Physical;  ///< `--mean-consistency`
  MeanPrior prior = MeanPrior::None;        ///< `--mean-prior`
  /// Ridge μ on the base parameters (relative, see `BaseLeastSquaresOptions`).
  /// With `MeanPrior::Nominal` and `ridge < 0` (the default), μ is chosen
  /// by `folds`-fold contiguous cross-validation over `ridge_grid`.
  double ridge = -1.0;
  std::vector<double> ridge_grid = {0.0, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0};
  int folds = 5;                            ///< contiguous blocks of rows (≥ 2)
  /// Per-joint weights of the stacked equations (N values > 0), or empty for 1.
  Vector joint_weights;
  RobotBaseOptions base;                    ///< how the base parameters are found (its `regressor` is replaced by `regressor`)
  ConsistencyOptions admm;                  ///< length_scale ≤ 0 (the default here) takes the robot's
  RegressorOptions regressor;               ///< Coulomb smoothing
  /// Also compute `Identification::base_covariance` and
  /// `joint_residual_variance` (the physics mean's predictive variance,
  /// docs/uncertainty.md "The physics mean"). O(N·b²·(N + b)) more.
  bool covariance = false;

  IdentifyOptions() { admm.length_scale = 0.0; }
  /// Throws `InvalidArgument` naming the field unless valid.
  void validate() const;
};

/// The result of `identify`.
struct Identification {
  Status status = Status::NotComputed;  ///< `Successful` or why not
  std::string message;
  int dof = 0;
  Index samples = 0;
  /// The 13N-layout indices of the parameters used (`IdentifyOptions::terms`).
  std::vector<Index> columns;
  /// Base parameters of those columns (indices into `columns`).
  BaseParameters base;
  /// The fit on those columns (`fit.parameters` has |columns| entries).
  ParameterFit fit;
  /// π in the full 13N layout (0 for unused columns).
  Vector parameters;
  /// The robot with π (`RobotModel::with_parameters`).
  RobotModel robot;
  double ridge = 0.0;             ///< μ used
  std::vector<double> cv_errors;  ///< validation RSS per `ridge_grid` entry (empty without CV)
  double length_scale = 1.0;      ///< L of the consistency metric (m)
  /// With `IdentifyOptions::covariance`: Σ_β (b × b, torque units² per
  /// parameter unit², rows and columns in the order of `base.independent`)
  /// of the base parameters β of Y_B·β = Y·π, the covariance of the
  /// (ridge) least-squares estimate with each joint's own noise:
  ///
  ///     Σ_β = A⁻¹ (Σ_j w_j⁴ σ̂_j² G_j + μ·s·σ̄²·I) A⁻¹,   A = Σ_j w_j² G_j + μ·s·I,
  ///
  /// G_j = Y_B,jᵀY_B,j of joint j over the data, w_j the joint weights, μ·s
  /// the ridge of `BaseLeastSquaresOptions`, σ̂_j² = `joint_residual_variance`
  /// and σ̄² = Σ_j w_j² RSS_j / (N·n − b) — exactly σ̄²·A⁻¹ (the ridge
  /// posterior, σ̂²·(WᵀW)⁻¹ at μ = 0) when every joint has the same noise.
  /// For a physically consistent fit whose constraint moved the predictions
  /// (`ConsistencyOutcome::Constrained`) it is the unconstrained problem's
  /// covariance: an approximation. Empty when `joint_residual_variance` is.
  Matrix base_covariance;
  /// With `IdentifyOptions::covariance`: σ̂_j² = RSS_j / (n − h_j) per joint
  /// (torque units², RSS_j = ‖τ_j − Y_j·π‖² over the n rows for the π found,
  /// h_j = w_j²·tr(A⁻¹G_j) the degrees of freedom the fit spends on joint j:
  /// Σ_j h_j = b without ridge and weights, so σ̂_j² is unbiased when every
  /// joint has the same noise and the pooled Σ_j RSS_j / Σ_j (n − h_j) is
  /// RSS / (N·n − b)). Empty without the option, when N·n ≤ b or some n ≤ h_j.
  Vector joint_residual_variance;
};

/// Identifies `robot`'s parameters from `data` (N = robot.dof() joints,
/// torques required): normal equations, base parameters, optional CV of the
/// prior's weight, `fit_parameters`. Throws `InvalidArgument` for a data set
/// whose N differs from the robot's, missing torques, or invalid options; a
/// numerical failure is `status` with `message`. O(n·N·p² + p³ + fit).
Identification identify(const RobotModel& robot, const Dataset& data, const IdentifyOptions& options = {});

/// Re-fits the parameters of `first` (an `identify` result of `robot` with
/// `options`) to another least-squares problem over the same columns: the
/// same base parameters, ridge μ (as chosen by `first`), prior, consistency
/// and length scale; `first`'s CV record kept, its covariance dropped. The
/// physics mean's joint solve uses it for its generalised least squares
/// (model/mean.hpp, `MeanFitting::Joint`). Throws `InvalidArgument` when
/// `problem` is not over `first.columns`. O(fit).
Identification refit_identification(const RobotModel& robot, const IdentifyOptions& options,
                                    const Identification& first, const LeastSquaresProblem& problem);

/// One line for people: "64 of 91 parameters identifiable (base), condition
/// number 48.1, consistent completion (least-squares predictions), 7 of 7
/// links physically consistent" (what `identify` and `fit --mean rbd` print).
std::string describe_identification(const Identification& id);

/// The identification as the JSON document `dynkern identify --out` writes
/// (docs/identification.md, "Reading the output").
std::string identification_to_json(const Identification& id);

}  // namespace dynkern
