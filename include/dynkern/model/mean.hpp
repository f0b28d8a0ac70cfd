#pragma once
/// \file
/// The physics mean of a model: τ = Y(q, q̇, q̈)·π + f(x), π the robot's
/// lumped parameters shared by all joints (a `RigidBodyPart`) and f the
/// kernel parts, fitted to what the physics leaves over (docs/guide.md,
/// "A physics mean: --mean rbd"; docs/identification.md for the fit of π).

#include <string>
#include <string_view>

#include "dynkern/identification/identify.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/parts.hpp"
#include "dynkern/robot/robot.hpp"

namespace dynkern {

/// How π and the kernel parts are fitted together (`fit --mean-fit`; the
/// back-fit by default: docs/generalisation.md measures both).
enum class MeanFitting {
  /// π identified alone, then the kernel parts fitted to its residual
  /// τ − Y·π: π is exactly `identify`'s.
  Backfit,
  /// π and the kernel parts at the optimum of one objective (the residual
  /// sum of squares plus each kernel part's ridge penalty): π by the
  /// generalised least squares Σ_j (τ_j − Y_j·π)ᵀ(I − S_j)(τ_j − Y_j·π),
  /// S_j the kernel part's smoother on the training rows (for exact KRR the
  /// Schur complement λ(K + λI)⁻¹ of the joint normal equations), under the
  /// same physical consistency and prior; the kernel's hyper-parameters
  /// are the back-fit's CV choices (docs/guide.md, "A physics mean").
  Joint,
};

/// "backfit" or "joint".
const char* to_string(MeanFitting fitting);
/// Parses "backfit" or "joint"; throws `InvalidArgument` naming `field`
/// (the caller's name of the setting, e.g. the CLI's "--mean-fit") and the
/// accepted names.
MeanFitting parse_mean_fitting(const std::string& name, std::string_view field = "mean fitting");

/// `FitOptions::mean`: the robot and how its parameters are identified.
struct MeanOptions {
  /// The robot: its kinematics, and its own mass properties and friction as
  /// the nominal parameters (`IdentifyOptions::prior`). Its N must be the
  /// data's.
  RobotModel robot;
  /// Terms (`--mean-terms`), consistency (`--mean-consistency`, physically
  /// consistent by default), prior (`--mean-prior`, its weight by contiguous
  /// CV over `identify.folds` blocks) and the Coulomb smoothing.
  IdentifyOptions identify;
  /// Keep the parameter covariance and the residual variance per joint in
  /// the part, for the predictive variance (`IdentifyOptions::covariance`;
  /// `fit_model` sets it from `SolverOptions::store_variance`).
  bool keep_variance = false;
  /// Back-fitted or jointly fitted with the kernel parts (no effect
  /// without them). With `keep_variance`, `Joint` keeps the posterior
  /// covariance of the joint model (docs/uncertainty.md), `Backfit` the
  /// identification's.
  MeanFitting fitting = MeanFitting::Backfit;
};

/// The fitted mean: the part and the identification behind it.
struct MeanFit {
  RigidBodyPart part;              ///< π of `identification`, every joint; not finalized
  Identification identification;   ///< `identify(robot, train, options.identify)`
};

/// Identifies π from `train` (`identify`) and wraps it as a model part.
/// Throws `InvalidArgument` when the robot's N differs from the data's, on
/// general data (x1..xd) or for invalid options; a failed fit is
/// `identification.status`. O(identify).
MeanFit fit_rigid_body_mean(const Dataset& train, const MeanOptions& options);

/// The mean's torques Y·π for the rows of X (n × 3N raw inputs): the part's
/// RNEA, n × N. O(n·N).
Matrix rigid_body_torques(const RigidBodyPart& part, const MatrixCRef& X);

/// A one-line summary of a fitted mean for the CLI and the model's record:
/// "rigid-body mean: 66 of 91 parameters identifiable (base), condition
/// number 12, consistent completion; 7 of 7 links physically consistent".
std::string describe_mean(const MeanFit& fit);

}  // namespace dynkern
