#include "dynkern/robot/robot.hpp"

#include <cmath>
#include <string>

#include "core/symmetric_eigen.hpp"
#include "dynkern/core/error.hpp"
#include "robot/chain.hpp"
#include "robot/trig.hpp"

namespace dynkern {

namespace {

std::string field(const std::string& where, const char* name) { return where + ": " + name; }

void check_finite(double value, const std::string& where, const char* name) {
  if (!std::isfinite(value)) throw_invalid(field(where, name), "a finite value", format_value(value));
}

void check_nonnegative(double value, const std::string& where, const char* name) {
  if (!std::isfinite(value) || value < 0.0) throw_invalid(field(where, name), "a finite value >= 0", format_value(value));
}

std::string format_triple(double x, double y, double z) {
  return "(" + format_value(x) + ", " + format_value(y) + ", " + format_value(z) + ")";
}

void check_finite3(const Eigen::Vector3d& v, const std::string& where, const char* name) {
  for (int r = 0; r < 3; ++r) {
    if (!std::isfinite(v(r))) throw_invalid(field(where, name), "finite coordinates", format_triple(v.x(), v.y(), v.z()));
  }
}

void check_finite_matrix(const Eigen::Matrix3d& m, const std::string& where, const char* name) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(m(r, c))) {
        throw_invalid(field(where, name), "finite entries",
                      format_value(m(r, c)) + " at row " + std::to_string(r + 1) + ", column " + std::to_string(c + 1));
      }
    }
  }
}

RneaLinkConstants derive_constants(const LinkParameters& link) {
  RneaLinkConstants k{};
  detail::sincos(link.alpha, k.sin_alpha, k.cos_alpha);
  k.px = link.a;
  k.py = link.d * k.sin_alpha;
  k.pz = link.d * k.cos_alpha;
  k.theta_offset = link.theta_offset;
  k.mass = link.mass;
  const Eigen::Vector3d& c = link.com;
  k.hx = link.mass * c.x();
  k.hy = link.mass * c.y();
  k.hz = link.mass * c.z();
  // Parallel-axis theorem: inertia about the frame origin.
  const Eigen::Matrix3d ic = 0.5 * (link.inertia + link.inertia.transpose());
  const Eigen::Matrix3d io = ic + link.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  k.ixx = io(0, 0);
  k.iyy = io(1, 1);
  k.izz = io(2, 2);
  k.ixy = io(0, 1);
  k.ixz = io(0, 2);
  k.iyz = io(1, 2);
  return k;
}

// Rot_x(α) with dynkern's sin/cos.
Eigen::Matrix3d rot_x(double alpha) {
  double s = 0.0, c = 0.0;
  detail::sincos(alpha, s, c);
  Eigen::Matrix3d r;
  r << 1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c;
  return r;
}

// The checks every general joint passes, whatever its mass properties.
void validate_kinematics(Joint& j, const std::string& where) {
  check_finite3(j.origin.translation(), where, "origin xyz");
  check_finite3(j.origin.rpy(), where, "origin rpy");
  check_finite_matrix(j.origin.rotation(), where, "origin rotation");
  check_finite3(j.axis, where, "axis");
  const double n2 = j.axis.squaredNorm();
  if (!(n2 > 0.0)) throw_invalid(field(where, "axis"), "a non-zero vector", format_triple(j.axis.x(), j.axis.y(), j.axis.z()));
  if (std::abs(n2 - 1.0) > 1e-12) j.axis /= std::sqrt(n2);
  const JointLimits& l = j.limits;
  for (const auto& [value, name] : {std::pair{l.lower, "lower"}, std::pair{l.upper, "upper"}}) {
    if (value.has_value()) check_finite(*value, where, name);
  }
  if (l.has_position() && !(*l.lower < *l.upper)) {
    throw_invalid(field(where, "limits"), "lower < upper", format_value(*l.lower) + " and " + format_value(*l.upper));
  }
  for (const auto& [value, name] : {std::pair{l.velocity, "velocity"}, std::pair{l.effort, "effort"}}) {
    if (value.has_value() && !(std::isfinite(*value) && *value > 0.0)) {
      throw_invalid(field(where, name), "a finite limit > 0", format_value(*value));
    }
  }
  check_finite(j.inertial.mass, where, "mass");
  check_finite3(j.inertial.com, where, "com");
  check_finite_matrix(j.inertial.inertia, where, "inertia");
  j.inertial.inertia = 0.5 * (j.inertial.inertia + j.inertial.inertia.transpose()).eval();
  check_finite(j.viscous, where, "viscous");
  check_finite(j.coulomb, where, "coulomb");
  check_finite(j.offset, where, "offset");
}

void check_physical_joint(const Joint& j, const std::string& where) {
  detail::check_mass_properties(j.inertial.mass, j.inertial.com, j.inertial.inertia, where);
  check_nonnegative(j.viscous, where, "viscous");
  check_nonnegative(j.coulomb, where, "coulomb");
}

void check_gravity(const Eigen::Vector3d& g) {
  for (int r = 0; r < 3; ++r) {
    if (!std::isfinite(g(r))) throw_invalid("gravity", "finite components", format_triple(g.x(), g.y(), g.z()));
  }
}

}  // namespace

const char* joint_type_name(JointType type) {
  switch (type) {
    case JointType::Revolute:
      return "revolute";
    case JointType::Continuous:
      return "continuous";
    case JointType::Prismatic:
      return "prismatic";
  }
  return "?";
}

Eigen::Matrix3d rpy_rotation(const Eigen::Vector3d& rpy) {
  double sr = 0.0, cr = 0.0, sp = 0.0, cp = 0.0, sy = 0.0, cy = 0.0;
  detail::sincos(rpy.x(), sr, cr);
  detail::sincos(rpy.y(), sp, cp);
  detail::sincos(rpy.z(), sy, cy);
  Eigen::Matrix3d r;
  r << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return r;
}

Pose Pose::from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Pose p;
  p.translation_ = xyz;
  p.rpy_ = rpy;
  p.rotation_ = rpy_rotation(rpy);
  return p;
}

Pose Pose::from_rotation(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  Pose p;
  p.rotation_ = rotation;
  p.translation_ = translation;
  const Eigen::Matrix3d& r = rotation;
  const double cp = std::hypot(r(0, 0), r(1, 0));
  const double pitch = std::atan2(-r(2, 0), cp);
  if (cp > 1e-12) {
    p.rpy_ = {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
  } else if (pitch > 0.0) {  // pitch = +π/2: only roll − yaw is defined
    p.rpy_ = {std::atan2(r(0, 1), r(1, 1)), pitch, 0.0};
  } else {  // pitch = −π/2: only roll + yaw is defined
    p.rpy_ = {std::atan2(-r(0, 1), r(1, 1)), pitch, 0.0};
  }
  return p;
}

std::string detail::link_label(int index, const std::string& name) {
  return "link " + std::to_string(index) + (name.empty() ? "" : " (" + name + ")");
}

void detail::check_mass_properties(double mass, const Eigen::Vector3d& com, const Eigen::Matrix3d& in,
                                   const std::string& where) {
  if (!std::isfinite(mass) || mass <= 0.0) throw_invalid(field(where, "mass"), "a finite value > 0", format_value(mass));
  check_finite3(com, where, "com");
  check_finite_matrix(in, where, "inertia");
  const double scale = in.cwiseAbs().maxCoeff();
  for (int r = 0; r < 3; ++r) {
    for (int c = r + 1; c < 3; ++c) {
      if (std::abs(in(r, c) - in(c, r)) > 1e-9 * scale) {
        throw_invalid(field(where, "inertia"), "a symmetric matrix",
                      "I(" + std::to_string(r + 1) + "," + std::to_string(c + 1) + ") = " + format_value(in(r, c)) +
                          " but I(" + std::to_string(c + 1) + "," + std::to_string(r + 1) +
                          ") = " + format_value(in(c, r)));
      }
    }
  }
  const Eigen::Vector3d p = detail::symmetric_eigen<Eigen::Matrix3d>(0.5 * (in + in.transpose()), false).values;  // ascending
  const std::string moments = "principal moments " + format_triple(p(0), p(1), p(2));
  if (!(p(0) > 0.0)) throw_invalid(field(where, "inertia"), "a positive definite matrix", moments);
  if (p(2) > p(0) + p(1) + 1e-9 * (p(0) + p(1) + p(2))) {
    throw_invalid(field(where, "inertia"),
                  "principal moments satisfying the triangle inequality (largest <= sum of the other two)", moments);
  }
}

void validate_link(const LinkParameters& link, int index) {
  const std::string where = "link " + std::to_string(index);
  check_finite(link.a, where, "a");
  check_finite(link.alpha, where, "alpha");
  check_finite(link.d, where, "d");
  check_finite(link.theta_offset, where, "theta_offset");
  detail::check_mass_properties(link.mass, link.com, link.inertia, where);
  check_nonnegative(link.viscous, where, "viscous");
  check_nonnegative(link.coulomb, where, "coulomb");
}

Joint dh_joint(const std::vector<LinkParameters>& links, int i) {
  const LinkParameters& l = links[static_cast<std::size_t>(i)];
  Joint j;
  j.name = "joint" + std::to_string(i + 1);
  j.link = "link" + std::to_string(i + 1);
  j.type = JointType::Revolute;
  // Origin F_{i−1}·Rot_z(θ_i) = Trans(a_{i−1}, 0, d_{i−1})·Rot_x(α_{i−1})·Rot_z(θ_i).
  double st = 0.0, ct = 0.0;
  detail::sincos(l.theta_offset, st, ct);
  Eigen::Matrix3d rz;
  rz << ct, -st, 0.0, st, ct, 0.0, 0.0, 0.0, 1.0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rot = rz;
  if (i > 0) {
    const LinkParameters& prev = links[static_cast<std::size_t>(i) - 1];
    xyz = {prev.a, 0.0, prev.d};
    rot = rot_x(prev.alpha) * rz;
  }
  j.origin = Pose::from_rotation(rot, xyz);
  j.axis = Eigen::Vector3d::UnitZ();
  // The inertial from DH frame i into L_i: x_L = Rot_x(α_i)·x + (a_i, 0, d_i).
  const Eigen::Matrix3d rx = rot_x(l.alpha);
  j.inertial.mass = l.mass;
  j.inertial.com = rx * l.com + Eigen::Vector3d(l.a, 0.0, l.d);
  const Eigen::Matrix3d moved = rx * (0.5 * (l.inertia + l.inertia.transpose())) * rx.transpose();
  j.inertial.inertia = 0.5 * (moved + moved.transpose());
  j.viscous = l.viscous;
  j.coulomb = l.coulomb;
  return j;
}

RobotModel::RobotModel(std::vector<LinkParameters> links, const Eigen::Vector3d& gravity)
    : links_(std::move(links)), gravity_(gravity) {
  if (links_.empty()) throw_invalid("links", "at least one link", "none");
  check_gravity(gravity_);
  constants_.reserve(links_.size());
  joints_.reserve(links_.size());
  joint_constants_.reserve(links_.size());
  for (std::size_t i = 0; i < links_.size(); ++i) {
    validate_link(links_[i], static_cast<int>(i) + 1);
    constants_.push_back(derive_constants(links_[i]));
    joints_.push_back(dh_joint(links_, static_cast<int>(i)));
    double pi[kLinkParameters];
    detail::standard_parameters(joints_.back().inertial, pi);
    joint_constants_.push_back(detail::joint_constants(joints_.back(), pi));
  }
}

RobotModel::RobotModel(std::vector<Joint> joints, const Eigen::Vector3d& gravity, InertialCheck check)
    : joints_(std::move(joints)), gravity_(gravity) {
  if (joints_.empty()) throw_invalid("joints", "at least one movable joint", "none");
  check_gravity(gravity_);
  joint_constants_.reserve(joints_.size());
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    Joint& j = joints_[i];
    const std::string where = detail::link_label(static_cast<int>(i) + 1, j.link);
    validate_kinematics(j, where);
    if (check == InertialCheck::Physical) check_physical_joint(j, where);
    double pi[kLinkParameters];
    detail::standard_parameters(j.inertial, pi);
    joint_constants_.push_back(detail::joint_constants(j, pi));
  }
}

void RobotModel::check_physical() const {
  if (is_dh()) return;  // validated on construction
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    check_physical_joint(joints_[i], detail::link_label(static_cast<int>(i) + 1, joints_[i].link));
  }
}

void RobotModel::set_torque_scale(std::vector<double> scale, std::optional<bool> with_friction) {
  if (!scale.empty()) {
    if (static_cast<int>(scale.size()) != dof()) {
      throw_invalid("torque_scale", std::to_string(dof()) + " entries (one per joint)", std::to_string(scale.size()));
    }
    for (std::size_t i = 0; i < scale.size(); ++i) {
      if (!std::isfinite(scale[i]) || scale[i] <= 0.0) {
        throw_invalid("torque_scale[" + std::to_string(i + 1) + "]", "a finite value > 0", format_value(scale[i]));
      }
    }
  }
  torque_scale_friction_ = scale.empty() ? std::nullopt : with_friction;
  torque_scale_ = std::move(scale);
}

void add_friction_torques(const RobotModel& model, const double* qd, double* tau, double coulomb_smoothing) {
  if (!(coulomb_smoothing >= 0.0) || !std::isfinite(coulomb_smoothing)) {
    throw_invalid("coulomb_smoothing", "a finite value >= 0", format_value(coulomb_smoothing));
  }
  for (int i = 0; i < model.dof(); ++i) {
    const Joint& j = model.joint(i);
    const double v = qd[i];
    tau[i] += j.viscous * v + j.coulomb * detail::coulomb_shape(v, coulomb_smoothing);
    if (j.offset != 0.0) tau[i] += j.offset;
  }
}

void add_friction_torques(const RobotModel& model, const VectorCRef& qd, Eigen::Ref<Vector> tau,
                          double coulomb_smoothing) {
  const int n = model.dof();
  if (qd.size() != n) throw_invalid("qd", std::to_string(n) + " entries", std::to_string(qd.size()));
  if (tau.size() != n) throw_invalid("tau", std::to_string(n) + " entries", std::to_string(tau.size()));
  add_friction_torques(model, qd.data(), tau.data(), coulomb_smoothing);
}

}  // namespace dynkern
