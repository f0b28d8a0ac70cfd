#pragma once
/// \file
/// The JSON robot file (docs/robot.md, "Robot file"):
///
///     {"gravity": [gx, gy, gz],
///      "links": [{"a": …, "alpha": …, "d": …, "theta_offset": …, "mass": …,
///                 "com": [x, y, z],
///                 "inertia": [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]],
///                 "viscous": …, "coulomb": …}, …],
///      "torque_scale": [s1, …, sN], "torque_scale_friction": true|false}
///
/// SI units, angles in radians. `gravity` defaults to (0, 0, −9.81);
/// `theta_offset`, `viscous` and `coulomb` default to 0; `torque_scale` (and
/// `torque_scale_friction`, which records whether the scale included
/// friction) appear only when known. Unknown fields are errors.

#include <string>
#include <string_view>

#include "dynkern/robot/robot.hpp"

namespace dynkern {

/// Parses a robot from JSON text. Throws `DataError` whose message starts
/// with `source` and names the link (1-based) and the field, e.g.
/// "robot.json: link 2: inertia: expected a positive definite matrix, got
/// principal moments (-0.1, 0.2, 0.3)"; covers malformed JSON, missing,
/// unknown or mistyped fields and every `RobotModel` validation rule.
RobotModel parse_robot_json(std::string_view text, std::string_view source = "robot file");

/// Reads and parses a robot file; `IoError` when it cannot be read.
RobotModel load_robot_json(const std::string& path);

/// The robot as JSON text (one line per link, shortest round-trip doubles:
/// parsing it back gives the same model bit for bit).
std::string robot_to_json(const RobotModel& robot);

/// Writes `robot_to_json(robot)` to `path` atomically (`AtomicOutputFile`).
void save_robot_json(const std::string& path, const RobotModel& robot);

}  // namespace dynkern
