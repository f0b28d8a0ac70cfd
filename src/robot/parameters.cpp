// The parameter vector π of a robot and the robot of a parameter vector
// (docs/robot.md, "Parameters"): standard parameters per link, friction per
// joint; the general chain's per-joint constants.
#include <cmath>
#include <limits>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/robot/robot.hpp"
#include "robot/chain.hpp"

namespace dynkern {

void detail::standard_parameters(const Inertial& inertial, double* pi) {
  const double m = inertial.mass;
  const Eigen::Vector3d& c = inertial.com;
  const Eigen::Matrix3d ic = 0.5 * (inertial.inertia + inertial.inertia.transpose());
  const Eigen::Matrix3d io = ic + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  pi[0] = m;
  pi[1] = m * c.x();
  pi[2] = m * c.y();
  pi[3] = m * c.z();
  pi[4] = io(0, 0);
  pi[5] = io(0, 1);
  pi[6] = io(0, 2);
  pi[7] = io(1, 1);
  pi[8] = io(1, 2);
  pi[9] = io(2, 2);
}

Inertial detail::inertial_of_parameters(const double* pi) {
  Inertial in;
  const double m = pi[0];
  const Eigen::Vector3d h(pi[1], pi[2], pi[3]);
  Eigen::Matrix3d io;
  io << pi[4], pi[5], pi[6], pi[5], pi[7], pi[8], pi[6], pi[8], pi[9];
  in.mass = m;
  if (m != 0.0) {
    in.com = h / m;
    in.inertia = io - m * (in.com.squaredNorm() * Eigen::Matrix3d::Identity() - in.com * in.com.transpose());
  } else if (h.isZero(0.0)) {
    in.inertia = io;
  } else {  // a first moment without mass has no centre of mass
    const double nan = std::numeric_limits<double>::quiet_NaN();
    in.com = Eigen::Vector3d::Constant(nan);
    in.inertia = Eigen::Matrix3d::Constant(nan);
  }
  return in;
}

RneaJointConstants detail::joint_constants(const Joint& j, const double* pi) {
  RneaJointConstants k{};
  const Eigen::Matrix3d& r = j.origin.rotation();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) k.rotation[3 * a + b] = r(a, b);
    k.translation[a] = j.origin.translation()(a);
    k.axis[a] = j.axis(a);
  }
  k.prismatic = j.type == JointType::Prismatic;
  k.mass = pi[0];
  k.hx = pi[1];
  k.hy = pi[2];
  k.hz = pi[3];
  k.ixx = pi[4];
  k.ixy = pi[5];
  k.ixz = pi[6];
  k.iyy = pi[7];
  k.iyz = pi[8];
  k.izz = pi[9];
  return k;
}

Vector RobotModel::parameters() const {
  const int n = dof();
  Vector pi(parameter_count(n));
  for (int i = 0; i < n; ++i) {
    const RneaJointConstants& k = joint_constants(i);
    const double values[kLinkParameters] = {k.mass, k.hx, k.hy, k.hz, k.ixx, k.ixy, k.ixz, k.iyy, k.iyz, k.izz};
    for (int p = 0; p < kLinkParameters; ++p) pi(kLinkParameters * i + p) = values[p];
    const Joint& j = joint(i);
    const int f = kLinkParameters * n + kJointFrictionParameters * i;
    pi(f) = j.viscous;
    pi(f + 1) = j.coulomb;
    pi(f + 2) = j.offset;
  }
  return pi;
}

RobotModel RobotModel::with_parameters(const VectorCRef& pi) const {
  const int n = dof();
  if (pi.size() != parameter_count(n)) {
    throw_invalid("parameters", std::to_string(parameter_count(n)) + " entries (13 per joint)", std::to_string(pi.size()));
  }
  for (Index k = 0; k < pi.size(); ++k) {
    if (!std::isfinite(pi(k))) throw_invalid("parameters[" + std::to_string(k + 1) + "]", "a finite value", format_value(pi(k)));
  }
  RobotModel out;
  out.joints_ = joints_;
  out.gravity_ = gravity_;
  out.base_link_ = base_link_;
  out.joint_constants_.reserve(joints_.size());
  for (int i = 0; i < n; ++i) {
    Joint& j = out.joints_[static_cast<std::size_t>(i)];
    const double* link = pi.data() + kLinkParameters * i;
    j.inertial = detail::inertial_of_parameters(link);
    const double* friction = pi.data() + kLinkParameters * n + kJointFrictionParameters * i;
    j.viscous = friction[0];
    j.coulomb = friction[1];
    j.offset = friction[2];
    out.joint_constants_.push_back(detail::joint_constants(j, link));
  }
  return out;
}

}  // namespace dynkern
