#pragma once
// The robot options every command that reads a robot shares: --robot FILE
// (dynkern JSON or URDF, told apart by content) and, for a URDF tree,
// --base-link and --tip-link (docs/robot.md, "Robot files").

#include <CLI/CLI.hpp>
#include <string>

#include "dynkern/robot/robot.hpp"

namespace dynkern::cli {

struct RobotOptions {
  std::string robot;
  std::string base_link;
  std::string tip_link;
  CLI::Option* robot_opt = nullptr;
};

/// Adds --robot (with `help`), --base-link and --tip-link to `cmd`.
void add_robot_options(CLI::App* cmd, RobotOptions& options, const std::string& help);

/// Whether --robot was given.
bool has_robot(const RobotOptions& options);

/// Loads the robot of --robot with the chain of --base-link / --tip-link
/// (`load_robot`); throws when a link option is given without --robot.
RobotModel load_robot_option(const RobotOptions& options);

/// Throws InvalidArgument "--robot: expected a robot with N joints (<what>),
/// got M joints in '<file>'" unless the robot has `dof` joints.
void require_robot_dof(const RobotOptions& options, const RobotModel& robot, int dof, const std::string& what);

}  // namespace dynkern::cli
