#pragma once
/// \file
/// The robot model: a serial chain of revolute joints described by standard
/// (distal) Denavit–Hartenberg parameters, per-link rigid-body parameters,
/// per-joint friction and a gravity vector (docs/robot.md).
///
/// Frames. Frame 0 is the base; frame i (i = 1 … N) is attached to the distal
/// end of link i and follows frame i−1 by
///
///     T_{i−1,i}(q_i) = Rot_z(q_i + θ_i) · Trans_z(d_i) · Trans_x(a_i) · Rot_x(α_i),
///
/// so joint i turns link i about the z axis of frame i−1. A link's centre of
/// mass and inertia tensor are expressed in its own frame i.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "dynkern/core/types.hpp"

namespace dynkern {

/// Parameters of link i and of the joint i that moves it. SI units: metres,
/// radians, kilograms, kg·m², N·m·s/rad, N·m.
struct LinkParameters {
  double a = 0.0;             ///< DH link length a_i (m): offset along x_i
  double alpha = 0.0;         ///< DH link twist α_i (rad): rotation about x_i
  double d = 0.0;             ///< DH link offset d_i (m): offset along z_{i−1}
  double theta_offset = 0.0;  ///< DH joint-angle offset θ_i (rad), added to q_i
  double mass = 1.0;          ///< link mass m_i (kg), > 0
  /// Centre of mass c_i in frame i (m).
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  /// Inertia tensor about the centre of mass, axes of frame i (kg·m²):
  /// symmetric positive definite, principal moments satisfying the triangle
  /// inequality (I_a ≤ I_b + I_c).
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity() * 1e-2;
  double viscous = 0.0;  ///< viscous friction coefficient b_i (N·m·s/rad), ≥ 0
  double coulomb = 0.0;  ///< Coulomb friction coefficient c_i (N·m), ≥ 0
};

/// Per-link constants derived once from `LinkParameters` for the dynamics
/// algorithms (read-only; the layout serves src/robot/rnea.cpp).
struct RneaLinkConstants {
  double cos_alpha, sin_alpha;  ///< cos α_i, sin α_i
  double px, py, pz;            ///< p*_i = (a_i, d_i sin α_i, d_i cos α_i): origin i−1 → i in frame i
  double theta_offset;          ///< θ_i
  double mass;                  ///< m_i
  double hx, hy, hz;            ///< first moment m_i·c_i in frame i
  /// Inertia about the origin of frame i: I_c + m(|c|²·1 − c·cᵀ).
  double ixx, iyy, izz, ixy, ixz, iyz;
};

/// A validated, immutable serial revolute robot (the Pinocchio "Model"): the
/// description plus derived constants, shared read-only by any number of
/// threads, each with its own `RneaWorkspace`. Only the optional torque scale
/// (used to normalise data sets, SPEC §4) may change after construction.
class RobotModel {
 public:
  /// A model with no links (dof 0); assign a real one before use.
  RobotModel() = default;

  /// Builds and validates a robot from its links (joint 1 first) and the
  /// gravity vector in the base frame (m/s²). Throws `InvalidArgument` naming
  /// the link (1-based) and the field, e.g. "link 2: mass: expected a finite
  /// value > 0, got -1", unless: there is at least one link; every number is
  /// finite; mass > 0; the inertia is symmetric (to 1e-9 relative) positive
  /// definite with principal moments satisfying the triangle inequality (to
  /// 1e-9 relative); viscous, coulomb ≥ 0. O(N).
  explicit RobotModel(std::vector<LinkParameters> links, const Eigen::Vector3d& gravity = standard_gravity());

  /// (0, 0, −9.81) m/s²: gravity along −z of the base frame (SPEC §4).
  static Eigen::Vector3d standard_gravity() { return {0.0, 0.0, -9.81}; }

  /// N, the number of joints.
  int dof() const { return static_cast<int>(links_.size()); }
  const std::vector<LinkParameters>& links() const { return links_; }
  /// Link i, 0-based.
  const LinkParameters& link(int i) const { return links_[static_cast<std::size_t>(i)]; }
  /// Gravity in the base frame (m/s²).
  const Eigen::Vector3d& gravity() const { return gravity_; }
  /// Derived constants of link i, 0-based.
  const RneaLinkConstants& constants(int i) const { return constants_[static_cast<std::size_t>(i)]; }

  /// Per-joint torque scale (N·m) by which normalised data sets divide the
  /// torques (SPEC §4); empty when not known.
  const std::vector<double>& torque_scale() const { return torque_scale_; }
  bool has_torque_scale() const { return !torque_scale_.empty(); }
  /// Whether the scale was computed from torques that included friction;
  /// unknown (nullopt) when the scale came from a file that does not say.
  std::optional<bool> torque_scale_friction() const { return torque_scale_friction_; }
  /// Sets the torque scale: N finite values > 0 (throws `InvalidArgument`
  /// otherwise), or an empty vector to clear it.
  void set_torque_scale(std::vector<double> scale, std::optional<bool> with_friction);

 private:
  std::vector<LinkParameters> links_;
  Eigen::Vector3d gravity_ = standard_gravity();
  std::vector<RneaLinkConstants> constants_;
  std::vector<double> torque_scale_;
  std::optional<bool> torque_scale_friction_;
};

/// Throws `InvalidArgument` (parameter "link <index>: <field>") unless `link`
/// satisfies the conditions listed at `RobotModel`'s constructor; `index` is
/// 1-based and only used in the message.
void validate_link(const LinkParameters& link, int index);

/// Friction torques τ_f,i = b_i·q̇_i + c_i·sign(q̇_i) (sign(0) = 0), added to
/// `tau` (N entries; SPEC §4). Throws `InvalidArgument` on size mismatch. O(N).
void add_friction_torques(const RobotModel& model, const VectorCRef& qd, Eigen::Ref<Vector> tau);

}  // namespace dynkern
