#pragma once
/// \file
/// The rigid-body regressor (SPEC §7, docs/robot.md "Regressor"): the joint
/// torques of a serial chain are linear in its parameters,
///
///     τ = Y(q, q̇, q̈)·π,   π = [π_1 … π_N, b_1, c_1, o_1, …, b_N, c_N, o_N],
///
/// with π_i = [m, m·c_x, m·c_y, m·c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz] the
/// standard parameters of link i in its frame (inertia about the frame
/// origin, I = I_c + m(|c|²·1 − c·cᵀ)) and, per joint j, the columns viscous
/// q̇_j, Coulomb s(q̇_j) and a constant offset 1. `RobotModel::parameters()`
/// is π of a robot, `RobotModel::with_parameters` the robot of a π, and
/// rnea(with_parameters(π)) + add_friction_torques = Y·π for every π.

#include "dynkern/core/types.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot.hpp"

namespace dynkern {

/// Options of the regressor.
struct RegressorOptions {
  /// ε of the Coulomb column: s(v) = tanh(v/ε) for ε > 0, sign(v) for ε = 0
  /// (sign(0) = 0), in rad/s (m/s for prismatic joints). Default 0.
  double coulomb_smoothing = 0.0;

  /// Throws `InvalidArgument` unless ε is finite and ≥ 0.
  void validate() const;
};

/// Y(q, q̇, q̈), N × 13N, of the robot's kinematics (its mass properties and
/// friction are not used): row i holds joint i's torque as a linear form in
/// π, columns 10j … 10j+9 link j's standard parameters (zero for j < i),
/// columns 10N + 3j … 10N + 3j + 2 joint j's friction (non-zero only in row
/// j). Gravity is the model's. Sizes are checked ("y: expected 7 x 91, got
/// …"). One forward pass and O(N²) projections of the joint axes onto the
/// link wrenches per sample (no N·10 Newton–Euler passes); allocation-free.
void regressor(const RobotModel& model, RneaWorkspace& ws, const VectorCRef& q, const VectorCRef& qd,
               const VectorCRef& qdd, MatrixRef y, const RegressorOptions& options = {});

/// As `regressor` on raw arrays of `model.dof()` doubles, writing the N × 13N
/// block column-major at `y` with leading dimension `ldy` ≥ N (so the rows of
/// many samples can be stacked in one matrix: y = Y.data() + s·N, ldy =
/// Y.rows()). Every entry of the block is written. The hot path: checks only
/// the workspace and `ldy`.
void regressor(const RobotModel& model, RneaWorkspace& ws, const double* q, const double* qd, const double* qdd,
               double* y, Index ldy, const RegressorOptions& options = {});

/// As the raw-array `regressor` for row `s` of a data set's inputs `x`
/// (n × 3N: the q, q̇, q̈ columns), copied through `state` (3N doubles of
/// scratch): what the identification and the physics mean's joint solve
/// call for each training row.
void regressor_of_row(const RobotModel& model, RneaWorkspace& ws, const MatrixCRef& x, Index s, double* state,
                      double* y, Index ldy, const RegressorOptions& options = {});

}  // namespace dynkern
