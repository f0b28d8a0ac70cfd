#pragma once
// Random states and general serial chains for the robot tests and
// benchmarks: random
// joint types (prismatic included), origins, axes and physically feasible
// links — as a RobotModel, and as URDF text written here independently of
// the library's writer (fixed intermediate links, rotated inertial frames
// and a fixed tool link exercise the reader's merging).
#include <Eigen/Dense>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dynkern/core/random.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot.hpp"

namespace dynkern::test {

// n values uniform in [−half_width, half_width].
inline Eigen::VectorXd random_vector(Rng& rng, int n, double half_width) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = rng.uniform(-half_width, half_width);
  return v;
}

// The rigid-body torques of one state (a fresh workspace).
inline Eigen::VectorXd rnea_of(const RobotModel& robot, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                               const Eigen::VectorXd& qdd) {
  RneaWorkspace ws(robot);
  Eigen::VectorXd tau(robot.dof());
  rnea(robot, ws, q, qd, qdd, tau);
  return tau;
}

inline Eigen::Vector3d random_vector3(Rng& rng, double half_width) {
  return {rng.uniform(-half_width, half_width), rng.uniform(-half_width, half_width), rng.uniform(-half_width, half_width)};
}

// Rot_z(y)·Rot_y(p)·Rot_x(r) with libm (independent of the library's).
inline Eigen::Matrix3d rpy_matrix(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// A real mass distribution: principal moments from three spreads, turned by
// a random rotation.
inline Inertial random_inertial(Rng& rng) {
  Inertial in;
  in.mass = rng.uniform(0.5, 5.0);
  in.com = random_vector3(rng, 0.2);
  double s[3];
  for (double& v : s) v = in.mass * std::pow(rng.uniform(0.02, 0.15), 2);
  const Eigen::Vector3d principal(s[1] + s[2], s[0] + s[2], s[0] + s[1]);
  const Eigen::Matrix3d r = rpy_matrix(random_vector3(rng, M_PI));
  in.inertia = r * principal.asDiagonal() * r.transpose();
  in.inertia = (0.5 * (in.inertia + in.inertia.transpose())).eval();
  return in;
}

inline Eigen::Vector3d random_axis(Rng& rng) {
  if (rng.uniform() < 0.4) {  // axis-aligned, either sign
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    a(static_cast<int>(rng.uniform(0.0, 3.0))) = rng.uniform() < 0.5 ? -1.0 : 1.0;
    return a;
  }
  return random_vector3(rng, 1.0).normalized();
}

inline JointType random_type(Rng& rng, bool prismatic) {
  const double u = rng.uniform();
  if (prismatic && u < 0.35) return JointType::Prismatic;
  return u < 0.7 ? JointType::Revolute : JointType::Continuous;
}

// A random chain of n joints with random origins, axes and links.
inline RobotModel random_chain(int n, std::uint64_t seed, bool prismatic = true,
                               const Eigen::Vector3d& gravity = RobotModel::standard_gravity()) {
  Rng rng(seed, 77);
  std::vector<Joint> joints(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    Joint& j = joints[static_cast<std::size_t>(i)];
    j.name = "j" + std::to_string(i + 1);
    j.link = "l" + std::to_string(i + 1);
    j.type = random_type(rng, prismatic);
    j.origin = Pose::from_xyz_rpy(random_vector3(rng, 0.3), random_vector3(rng, M_PI));
    j.axis = random_axis(rng);
    j.inertial = random_inertial(rng);
    j.viscous = rng.uniform(0.0, 0.5);
    j.coulomb = rng.uniform(0.0, 0.5);
    if (j.type == JointType::Prismatic) {
      j.limits.lower = -0.3;
      j.limits.upper = 0.5;
    }
  }
  return RobotModel(std::move(joints), gravity);
}

inline std::string urdf_number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

inline std::string urdf_triple(const Eigen::Vector3d& v) {
  return urdf_number(v.x()) + " " + urdf_number(v.y()) + " " + urdf_number(v.z());
}

// <link> with an inertial whose frame is turned by a random rpy (the tensor
// written in that frame).
inline std::string urdf_link(const std::string& name, const Inertial& in, Rng& rng) {
  const Eigen::Vector3d rpy = random_vector3(rng, M_PI);
  const Eigen::Matrix3d r = rpy_matrix(rpy);
  const Eigen::Matrix3d i = r.transpose() * in.inertia * r;
  return "  <link name=\"" + name + "\">\n    <inertial>\n      <origin xyz=\"" + urdf_triple(in.com) + "\" rpy=\"" +
         urdf_triple(rpy) + "\"/>\n      <mass value=\"" + urdf_number(in.mass) + "\"/>\n      <inertia ixx=\"" +
         urdf_number(i(0, 0)) + "\" ixy=\"" + urdf_number(i(0, 1)) + "\" ixz=\"" + urdf_number(i(0, 2)) + "\" iyy=\"" +
         urdf_number(i(1, 1)) + "\" iyz=\"" + urdf_number(i(1, 2)) + "\" izz=\"" + urdf_number(i(2, 2)) +
         "\"/>\n    </inertial>\n  </link>\n";
}

inline std::string urdf_joint(const std::string& name, const char* type, const std::string& parent,
                              const std::string& child, const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy,
                              const Eigen::Vector3d& axis) {
  std::string s = "  <joint name=\"" + name + "\" type=\"" + type + "\">\n    <parent link=\"" + parent +
                  "\"/>\n    <child link=\"" + child + "\"/>\n    <origin xyz=\"" + urdf_triple(xyz) + "\" rpy=\"" +
                  urdf_triple(rpy) + "\"/>\n";
  if (std::string(type) != "fixed") s += "    <axis xyz=\"" + urdf_triple(axis) + "\"/>\n";
  if (std::string(type) == "revolute") s += "    <limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"2\"/>\n";
  if (std::string(type) == "prismatic") s += "    <limit lower=\"-0.3\" upper=\"0.5\" effort=\"100\" velocity=\"1\"/>\n";
  return s + "  </joint>\n";
}

struct UrdfChain {
  std::string text;
  std::string base = "base";
  std::string tip;      // the last movable link
  std::string tool;     // a fixed link after the tip ("" if none)
  int dof = 0;
};

// A random chain as URDF: before a random half of the joints a fixed
// intermediate link with mass, after the last one a fixed tool link with
// mass (when `tool`), inertial frames rotated. The base link has no inertial.
inline UrdfChain random_urdf_chain(int n, std::uint64_t seed, bool prismatic = true, bool tool = true) {
  Rng rng(seed, 78);
  UrdfChain c;
  c.dof = n;
  std::string body = "  <link name=\"base\"/>\n";
  std::string parent = "base";
  for (int i = 1; i <= n; ++i) {
    const std::string k = std::to_string(i);
    if (rng.uniform() < 0.5) {
      body += urdf_joint("fix" + k, "fixed", parent, "mid" + k, random_vector3(rng, 0.2), random_vector3(rng, M_PI), {});
      body += urdf_link("mid" + k, random_inertial(rng), rng);
      parent = "mid" + k;
    }
    const JointType type = random_type(rng, prismatic);
    body += urdf_joint("j" + k, joint_type_name(type), parent, "l" + k, random_vector3(rng, 0.3), random_vector3(rng, M_PI),
                       random_axis(rng));
    body += urdf_link("l" + k, random_inertial(rng), rng);
    parent = "l" + k;
  }
  c.tip = parent;
  if (tool) {
    body += urdf_joint("tool_joint", "fixed", parent, "tool", random_vector3(rng, 0.2), random_vector3(rng, M_PI), {});
    body += urdf_link("tool", random_inertial(rng), rng);
    c.tool = "tool";
  }
  c.text = "<?xml version=\"1.0\"?>\n<robot name=\"random\">\n" + body + "</robot>\n";
  return c;
}

}  // namespace dynkern::test
