#pragma once
/// \file
/// Rigid-body inverse dynamics of a `RobotModel` by the recursive
/// Newton–Euler algorithm (Luh, Walker & Paul 1980; Craig, "Introduction to
/// Robotics", §6.5), in the Pinocchio pattern: a const model, a reusable
/// workspace, free functions that allocate nothing.
///
///     τ = M(q)·q̈ + C(q, q̇)·q̇ + g(q)        (paper eq. (4))
///
/// Friction is not part of these functions; see `add_friction_torques`.
///
/// Every function works on any `RobotModel`: a general chain (revolute,
/// continuous and prismatic joints; q in rad or m, q̇ in rad/s or m/s, q̈ in
/// rad/s² or m/s², τ in N·m or N) takes the general recursion; a DH robot
/// (`is_dh()`) a fast path in DH frames that agrees with the general one to
/// rounding. The mass properties are used as they are — any standard
/// parameters, physically consistent or not (`RobotModel::with_parameters`).

#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/robot/robot.hpp"

namespace dynkern {

/// Scratch space of the dynamics algorithms (and of `regressor`) for one
/// robot size: per-link kinematic and force quantities. Create once per
/// thread and reuse; the algorithms then allocate nothing.
class RneaWorkspace {
 public:
  /// Workspace for robots with `dof` joints (`dof` ≥ 0).
  explicit RneaWorkspace(int dof);
  /// Workspace sized for `model`.
  explicit RneaWorkspace(const RobotModel& model) : RneaWorkspace(model.dof()) {}

  /// The number of joints the workspace serves.
  int dof() const { return dof_; }
  /// Raw scratch storage (layout private to src/robot/rnea.cpp).
  double* data() { return buffer_.data(); }

 private:
  int dof_ = 0;
  std::vector<double> buffer_;
};

/// Joint torques τ = M(q)q̈ + C(q, q̇)q̇ + g(q) (N·m) of the rigid-body model,
/// without friction. Inputs: q (rad), q̇ (rad/s), q̈ (rad/s²), N entries each;
/// `tau` receives N entries. Throws `InvalidArgument` ("q: expected 7
/// entries, got 6") on a size mismatch with the model or the workspace.
/// O(N), allocation-free.
void rnea(const RobotModel& model, RneaWorkspace& ws, const VectorCRef& q, const VectorCRef& qd,
          const VectorCRef& qdd, Eigen::Ref<Vector> tau);

/// As `rnea` on raw arrays of `model.dof()` doubles each: the hot path (no
/// size checks beyond the workspace's).
void rnea(const RobotModel& model, RneaWorkspace& ws, const double* q, const double* qd, const double* qdd,
          double* tau);

/// Gravity torques g(q) = rnea(q, 0, 0) (N·m). O(N).
void gravity_torques(const RobotModel& model, RneaWorkspace& ws, const VectorCRef& q, Eigen::Ref<Vector> tau);

/// Coriolis and centrifugal torques C(q, q̇)·q̇ = rnea(q, q̇, 0) − g(q), computed
/// directly with gravity switched off (N·m). O(N).
void bias_torques(const RobotModel& model, RneaWorkspace& ws, const VectorCRef& q, const VectorCRef& qd,
                  Eigen::Ref<Vector> tau);

/// The joint-space mass matrix M(q) (N × N, kg·m²), column j being the
/// torques of unit acceleration of joint j at rest without gravity (N
/// Newton–Euler passes sharing one evaluation of the joint rotations). The
/// result is symmetric positive definite up to rounding; it is not
/// symmetrised. `m` must be N × N. O(N²).
void mass_matrix(const RobotModel& model, RneaWorkspace& ws, const VectorCRef& q, MatrixRef m);

}  // namespace dynkern
