#pragma once
/// \file
/// The robot model: a serial chain of movable joints in the URDF/KDL
/// convention (docs/robot.md, "The model"), per-link rigid-body parameters,
/// per-joint friction and a gravity vector. Robots described by standard
/// (distal) Denavit–Hartenberg parameters convert exactly into that form and
/// keep a fast path of their own.
///
/// General chain. Frame 0 is the base link. Joint i (i = 1 … N) sits at a
/// fixed `origin` (a rigid transform from link i−1's frame to the joint
/// frame, URDF `<origin xyz rpy>`); link i's frame is the joint frame moved by
/// the joint: turned by q_i about the unit `axis` (revolute, continuous) or
/// shifted by q_i along it (prismatic). Link i's inertial parameters are in
/// link i's frame.
///
/// DH chain. Frame i follows frame i−1 by
///
///     T_{i−1,i}(q_i) = Rot_z(q_i + θ_i) · Trans_z(d_i) · Trans_x(a_i) · Rot_x(α_i),
///
/// so joint i turns link i about the z axis of frame i−1, and a link's centre
/// of mass and inertia are in its (distal) frame i. With
/// F_i = Trans_z(d_i)·Trans_x(a_i)·Rot_x(α_i) (F_0 = identity), the same
/// robot as a general chain has joint origins F_{i−1}·Rot_z(θ_i), axes z and
/// link frames L_i = DH frame i · F_i⁻¹, the inertials moved by F_i.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dynkern/core/types.hpp"

namespace dynkern {

/// The kind of a movable joint (URDF joint types; `fixed` joints are merged
/// into their parent link when a URDF is read, `floating` and `planar` are
/// not supported).
enum class JointType {
  Revolute,    ///< rotation about the axis by q (rad), normally with position limits
  Continuous,  ///< rotation about the axis by q (rad), no position limits
  Prismatic,   ///< translation along the axis by q (m)
};

/// "revolute", "continuous" or "prismatic" (the URDF spelling).
const char* joint_type_name(JointType type);

/// Whether the joint turns (revolute or continuous) rather than slides.
inline bool is_rotational(JointType type) { return type != JointType::Prismatic; }

/// A rigid transform from a parent frame to a child frame, x_parent =
/// rotation · x_child + translation — URDF's `<origin xyz rpy>` with
/// rotation = Rot_z(yaw)·Rot_y(pitch)·Rot_x(roll). Holds the rotation as a
/// 3 × 3 matrix for the algorithms and the roll-pitch-yaw angles for writing
/// files; both always describe the same rotation.
class Pose {
 public:
  /// The identity.
  Pose() = default;
  /// From URDF's xyz (m) and rpy (rad); the rotation is computed with
  /// dynkern's own sin/cos, so it is the same on every platform.
  static Pose from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);
  /// From a rotation matrix (orthonormal, determinant +1, to rounding; not
  /// checked) and a translation; the rotation is stored as given and the
  /// roll-pitch-yaw angles are derived from it (yaw = 0 at pitch = ±π/2).
  static Pose from_rotation(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);

  /// The rotation matrix (columns: the child axes in parent coordinates).
  const Eigen::Matrix3d& rotation() const { return rotation_; }
  /// The translation (m): the child origin in parent coordinates (URDF xyz).
  const Eigen::Vector3d& translation() const { return translation_; }
  /// Roll, pitch, yaw (rad) of the rotation (URDF rpy).
  const Eigen::Vector3d& rpy() const { return rpy_; }

 private:
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_ = Eigen::Vector3d::Zero();
};

/// Rot_z(yaw)·Rot_y(pitch)·Rot_x(roll) (URDF's convention), with dynkern's
/// sin/cos.
Eigen::Matrix3d rpy_rotation(const Eigen::Vector3d& rpy);

/// The rigid-body parameters of one link (URDF `<inertial>` with its origin
/// folded in): mass, centre of mass in the link frame, and the inertia tensor
/// about the centre of mass in link-frame axes. SI: kg, m, kg·m².
struct Inertial {
  double mass = 0.0;                                    ///< m (kg)
  Eigen::Vector3d com = Eigen::Vector3d::Zero();        ///< centre of mass c (m), link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();    ///< I_c about the COM, link axes (kg·m²)
};

/// Joint limits as a URDF `<limit>` gives them; each may be absent. Units
/// follow the joint type: rad, rad/s, N·m (rotational) or m, m/s, N
/// (prismatic).
struct JointLimits {
  std::optional<double> lower;     ///< lowest position
  std::optional<double> upper;     ///< highest position
  std::optional<double> velocity;  ///< largest |q̇| (> 0)
  std::optional<double> effort;    ///< largest |τ| (> 0)

  /// Whether both position limits are given (then lower < upper).
  bool has_position() const { return lower.has_value() && upper.has_value(); }
};

/// Movable joint i of a general chain and link i, which it moves.
struct Joint {
  std::string name;  ///< joint name (URDF), for messages and files; may be empty
  std::string link;  ///< name of link i (the joint's child link); may be empty
  JointType type = JointType::Revolute;  ///< what the joint does
  /// Fixed transform from link i−1's frame (the base for i = 1) to the joint frame.
  Pose origin;
  /// Unit axis of rotation or translation in the joint frame (a non-unit
  /// vector is normalised by `RobotModel`).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  /// Link i's mass properties in link i's frame.
  Inertial inertial;
  /// Position, velocity and effort limits (URDF `<limit>`).
  JointLimits limits;
  /// Viscous friction b_i (URDF `<dynamics damping>`): N·m·s/rad or N·s/m.
  double viscous = 0.0;
  /// Coulomb friction c_i (URDF `<dynamics friction>`): N·m or N.
  double coulomb = 0.0;
  /// Constant torque (force) offset o_i, N·m or N: not part of URDF; set by
  /// identified models (`RobotModel::with_parameters`), 0 otherwise.
  double offset = 0.0;
};

/// Parameters of link i of a DH chain and of the joint i that moves it
/// (always revolute). SI units: metres, radians, kilograms, kg·m², N·m·s/rad, N·m.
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

/// Per-link constants of the DH fast path, derived once from
/// `LinkParameters` (read-only; the layout serves src/robot/rnea.cpp).
struct RneaLinkConstants {
  double cos_alpha, sin_alpha;  ///< cos α_i, sin α_i
  double px, py, pz;            ///< p*_i = (a_i, d_i sin α_i, d_i cos α_i): origin i−1 → i in frame i
  double theta_offset;          ///< θ_i
  double mass;                  ///< m_i
  double hx, hy, hz;            ///< first moment m_i·c_i in frame i
  /// Inertia about the origin of frame i: I_c + m(|c|²·1 − c·cᵀ).
  double ixx, iyy, izz, ixy, ixz, iyz;
};

/// Per-joint constants of the general chain (read-only; the layout serves
/// src/robot/): the joint origin, the axis and link i's standard parameters.
struct RneaJointConstants {
  double rotation[9];     ///< origin rotation, row-major (joint frame → link i−1 frame)
  double translation[3];  ///< origin translation in link i−1's frame (m)
  double axis[3];         ///< unit joint axis (joint frame = link frame axes)
  bool prismatic;         ///< translation (true) or rotation (false) by q
  /// Link i's standard parameters in its frame: m, m·c, and the inertia
  /// about the frame origin (xx, xy, xz, yy, yz, zz) — π_i of `parameters()`.
  double mass, hx, hy, hz, ixx, ixy, ixz, iyy, iyz, izz;
};

/// How much a `RobotModel` checks the links' mass properties.
enum class InertialCheck {
  /// Physically feasible: mass > 0, inertia symmetric positive definite with
  /// the triangle inequality, friction ≥ 0 (required to simulate).
  Physical,
  /// Finite numbers only: any standard parameters, e.g. identified lumped
  /// ones (`with_parameters`), or links of a URDF checked later.
  None,
};

/// Standard parameters per link in π: [m, m·c_x, m·c_y, m·c_z, I_xx, I_xy,
/// I_xz, I_yy, I_yz, I_zz] with the inertia about the link frame origin in
/// link axes, I = I_c + m(|c|²·1 − c·cᵀ).
inline constexpr int kLinkParameters = 10;
/// Friction parameters per joint in π: [viscous b, Coulomb c, offset o].
inline constexpr int kJointFrictionParameters = 3;
/// The length of π for N joints: 13N (10N link parameters, then 3N friction).
inline constexpr int parameter_count(int dof) { return (kLinkParameters + kJointFrictionParameters) * dof; }

/// A validated, immutable serial robot (the Pinocchio "Model"): the chain
/// description plus derived constants, shared read-only by any number of
/// threads, each with its own `RneaWorkspace`. Every robot is a general
/// chain (`joints()`); a robot built from DH parameters also keeps them
/// (`is_dh()`, `links()`) and its dynamics take a DH-specific fast path. Only
/// the optional torque scale (used to normalise data sets, SPEC §4) and the
/// base link's name may change after construction.
class RobotModel {
 public:
  /// A model with no links (dof 0); assign a real one before use.
  RobotModel() = default;

  /// Builds and validates a DH robot from its links (joint 1 first) and the
  /// gravity vector in the base frame (m/s²). Throws `InvalidArgument` naming
  /// the link (1-based) and the field, e.g. "link 2: mass: expected a finite
  /// value > 0, got -1", unless: there is at least one link; every number is
  /// finite; mass > 0; the inertia is symmetric (to 1e-9 relative) positive
  /// definite with principal moments satisfying the triangle inequality (to
  /// 1e-9 relative); viscous, coulomb ≥ 0. O(N).
  explicit RobotModel(std::vector<LinkParameters> links, const Eigen::Vector3d& gravity = standard_gravity());

  /// Builds and validates a general chain (joint 1 first). Always checked:
  /// at least one joint; every number finite; a non-zero axis (normalised
  /// when its squared length is not 1 to 1e-12); lower < upper when both
  /// position limits are given, velocity and effort limits > 0. With
  /// `InertialCheck::Physical` also the mass-property and friction rules of
  /// the DH constructor. Errors name the link: "link 3 (forearm): mass: …".
  /// Inertias are symmetrised. O(N).
  RobotModel(std::vector<Joint> joints, const Eigen::Vector3d& gravity,
             InertialCheck check = InertialCheck::Physical);

  /// (0, 0, −9.81) m/s²: gravity along −z of the base frame (SPEC §4).
  static Eigen::Vector3d standard_gravity() { return {0.0, 0.0, -9.81}; }

  /// N, the number of movable joints.
  int dof() const { return static_cast<int>(joints_.size()); }
  /// The chain, joint 1 first (for a DH robot, its exact conversion).
  const std::vector<Joint>& joints() const { return joints_; }
  /// Joint i, 0-based.
  const Joint& joint(int i) const { return joints_[static_cast<std::size_t>(i)]; }
  /// Whether the robot was built from DH parameters (then `links()` holds them).
  bool is_dh() const { return !links_.empty(); }
  /// The DH links, joint 1 first; empty unless `is_dh()`.
  const std::vector<LinkParameters>& links() const { return links_; }
  /// DH link i, 0-based (precondition: `is_dh()`).
  const LinkParameters& link(int i) const { return links_[static_cast<std::size_t>(i)]; }
  /// Gravity in the base frame (m/s²).
  const Eigen::Vector3d& gravity() const { return gravity_; }
  /// DH fast-path constants of link i, 0-based (precondition: `is_dh()`).
  const RneaLinkConstants& constants(int i) const { return constants_[static_cast<std::size_t>(i)]; }
  /// General-chain constants of joint i, 0-based.
  const RneaJointConstants& joint_constants(int i) const { return joint_constants_[static_cast<std::size_t>(i)]; }

  /// Name of the base link (URDF), for messages and files; "base" by default.
  const std::string& base_link() const { return base_link_; }
  /// Sets the base link's name.
  void set_base_link(std::string name) { base_link_ = std::move(name); }

  /// The robot's parameter vector π (13N entries): per link the 10 standard
  /// parameters (`kLinkParameters` order) in link frames of the general
  /// chain, then per joint [viscous, Coulomb, offset]. Exactly the vector
  /// with which `regressor` gives τ = Y·π = rnea + friction. O(N).
  Vector parameters() const;

  /// The same chain with the mass properties and friction of `pi` (13N
  /// entries, finite; any values — not necessarily physically consistent,
  /// e.g. an identified lumped π): its dynamics use π exactly. The joints'
  /// `inertial` is derived (c = h/m and I_c = I − m(|c|²·1 − c·cᵀ) for m ≠ 0;
  /// for m = 0 the com is 0 and I_c = I when h = 0, NaN otherwise — such a
  /// link cannot be written to a file). The result is a general chain
  /// (not DH), not physically checked, and has no torque scale. Throws
  /// `InvalidArgument` for a wrong size or non-finite entries. O(N).
  RobotModel with_parameters(const VectorCRef& pi) const;

  /// Throws `InvalidArgument` naming the link and field unless every link's
  /// mass properties and friction pass `InertialCheck::Physical` (what
  /// simulation needs). O(N).
  void check_physical() const;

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
  std::vector<Joint> joints_;
  std::vector<LinkParameters> links_;
  Eigen::Vector3d gravity_ = standard_gravity();
  std::vector<RneaLinkConstants> constants_;
  std::vector<RneaJointConstants> joint_constants_;
  std::string base_link_ = "base";
  std::vector<double> torque_scale_;
  std::optional<bool> torque_scale_friction_;
};

/// Throws `InvalidArgument` (parameter "link <index>: <field>") unless `link`
/// satisfies the conditions listed at `RobotModel`'s DH constructor; `index`
/// is 1-based and only used in the message.
void validate_link(const LinkParameters& link, int index);

/// Joint i of the general chain that is exactly DH link i (0-based) of
/// `links`: origin F_{i−1}·Rot_z(θ_i), axis z, the inertial moved by F_i,
/// revolute without limits, the same friction. O(1).
Joint dh_joint(const std::vector<LinkParameters>& links, int i);

/// Friction and offset torques τ_f,i = b_i·q̇_i + c_i·s(q̇_i) + o_i added to
/// `tau` (N entries; SPEC §4), with s = sign (sign(0) = 0) when
/// `coulomb_smoothing` ε = 0 and s(v) = tanh(v/ε) for ε > 0; o_i is added
/// only where it is non-zero. Throws `InvalidArgument` on size mismatch or
/// ε < 0. O(N).
void add_friction_torques(const RobotModel& model, const VectorCRef& qd, Eigen::Ref<Vector> tau,
                          double coulomb_smoothing = 0.0);

/// As `add_friction_torques` on raw arrays of `model.dof()` doubles (the hot
/// path: no size checks).
void add_friction_torques(const RobotModel& model, const double* qd, double* tau, double coulomb_smoothing = 0.0);

}  // namespace dynkern
