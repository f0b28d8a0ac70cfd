// Writing a RobotModel as URDF text (docs/robot.md, "URDF").
#include <charconv>
#include <cmath>
#include <set>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/robot/robot_urdf.hpp"
#include "robot/chain.hpp"

namespace dynkern {

namespace {

// Shortest decimal form that reads back as the same double.
std::string urdf_number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string triple(const Eigen::Vector3d& v) { return urdf_number(v.x()) + " " + urdf_number(v.y()) + " " + urdf_number(v.z()); }

std::string escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// Names as written: the model's, or "<prefix><i>" where one is empty or taken.
std::string unique_name(const std::string& name, const std::string& fallback, std::set<std::string>& used) {
  std::string n = name.empty() || used.count(name) ? fallback : name;
  while (used.count(n)) n += "_";
  used.insert(n);
  return n;
}

std::string limit_element(const Joint& j) {
  const JointLimits& l = j.limits;
  const std::string rates = " effort=\"" + urdf_number(l.effort.value_or(0.0)) + "\" velocity=\"" + urdf_number(l.velocity.value_or(0.0)) + "\"";
  if (l.has_position()) return "    <limit lower=\"" + urdf_number(*l.lower) + "\" upper=\"" + urdf_number(*l.upper) + "\"" + rates + "/>\n";
  if (j.type == JointType::Prismatic || l.effort || l.velocity) return "    <limit" + rates + "/>\n";
  return "";
}

std::string inertial_element(const Inertial& in, int index) {
  if (!in.com.allFinite() || !in.inertia.allFinite()) {
    throw_invalid("link " + std::to_string(index) + ": com",
                  "a centre of mass (URDF cannot hold a first moment without mass)", "mass 0");
  }
  const Eigen::Matrix3d& i = in.inertia;
  return "    <inertial>\n      <origin xyz=\"" + triple(in.com) + "\" rpy=\"0 0 0\"/>\n      <mass value=\"" + urdf_number(in.mass) +
         "\"/>\n      <inertia ixx=\"" + urdf_number(i(0, 0)) + "\" ixy=\"" + urdf_number(i(0, 1)) + "\" ixz=\"" + urdf_number(i(0, 2)) +
         "\" iyy=\"" + urdf_number(i(1, 1)) + "\" iyz=\"" + urdf_number(i(1, 2)) + "\" izz=\"" + urdf_number(i(2, 2)) + "\"/>\n    </inertial>\n";
}

}  // namespace

std::string robot_to_urdf(const RobotModel& robot, std::string_view name) {
  if (robot.gravity() != RobotModel::standard_gravity()) {
    const Eigen::Vector3d& g = robot.gravity();
    throw_invalid("gravity", "(0, 0, -9.81) m/s^2 (URDF has no gravity)",
                  "(" + urdf_number(g.x()) + ", " + urdf_number(g.y()) + ", " + urdf_number(g.z()) + ")");
  }
  std::set<std::string> links, joints;
  std::string parent = unique_name(robot.base_link(), "base", links);
  std::string out = "<?xml version=\"1.0\"?>\n<!-- Written by dynkern (docs/robot.md). -->\n<robot name=\"" +
                    escaped(std::string(name)) + "\">\n  <link name=\"" + escaped(parent) + "\"/>\n";
  for (int i = 0; i < robot.dof(); ++i) {
    const Joint& j = robot.joint(i);
    const std::string index = std::to_string(i + 1);
    const std::string joint_name = unique_name(j.name, "joint" + index, joints);
    const std::string link_name = unique_name(j.link, "link" + index, links);
    const char* type = j.type == JointType::Revolute && !j.limits.has_position() ? "continuous" : joint_type_name(j.type);
    out += "  <joint name=\"" + escaped(joint_name) + "\" type=\"" + type + "\">\n    <parent link=\"" + escaped(parent) +
           "\"/>\n    <child link=\"" + escaped(link_name) + "\"/>\n    <origin xyz=\"" + triple(j.origin.translation()) +
           "\" rpy=\"" + triple(j.origin.rpy()) + "\"/>\n    <axis xyz=\"" + triple(j.axis) + "\"/>\n" + limit_element(j);
    if (j.viscous != 0.0 || j.coulomb != 0.0) {
      out += "    <dynamics damping=\"" + urdf_number(j.viscous) + "\" friction=\"" + urdf_number(j.coulomb) + "\"/>\n";
    }
    if (j.offset != 0.0) out += "    <!-- dynkern: torque offset " + urdf_number(j.offset) + " (not part of URDF) -->\n";
    out += "  </joint>\n  <link name=\"" + escaped(link_name) + "\">\n" + inertial_element(j.inertial, i + 1) + "  </link>\n";
    parent = link_name;
  }
  return out + "</robot>\n";
}

void save_robot_urdf(const std::string& path, const RobotModel& robot) {
  detail::write_text_file(path, robot_to_urdf(robot));
}

}  // namespace dynkern
