#include "robot_options.hpp"

#include "dynkern/core/error.hpp"
#include "dynkern/robot/robot_file.hpp"

namespace dynkern::cli {

void add_robot_options(CLI::App* cmd, RobotOptions& o, const std::string& help) {
  o.robot_opt = cmd->add_option("--robot", o.robot, help);
  cmd->add_option("--base-link", o.base_link,
                  "URDF robots: the chain's base link (default: the URDF's root link)");
  cmd->add_option("--tip-link", o.tip_link,
                  "URDF robots: the chain's last link (default: the one chain reached through movable joints)");
}

bool has_robot(const RobotOptions& o) { return o.robot_opt != nullptr && o.robot_opt->count() > 0; }

RobotModel load_robot_option(const RobotOptions& o) {
  if (!has_robot(o)) {
    const char* given = !o.base_link.empty() ? "--base-link" : "--tip-link";
    throw_invalid(given, "--robot FILE (a URDF robot) as well", "no --robot");
  }
  ChainSelection selection;
  selection.base_link = o.base_link;
  selection.tip_link = o.tip_link;
  return load_robot(o.robot, selection);
}

void require_robot_dof(const RobotOptions& o, const RobotModel& robot, int dof, const std::string& what) {
  if (robot.dof() != dof) {
    throw_invalid("--robot", "a robot with " + std::to_string(dof) + " joints (" + what + ")",
                  std::to_string(robot.dof()) + " joints in '" + o.robot + "'");
  }
}

}  // namespace dynkern::cli
