#pragma once
/// \file
/// Robots from URDF files (docs/robot.md, "URDF"), read with urdfdom
/// (Debian's liburdfdom-dev): one serial chain of a URDF tree becomes a
/// general `RobotModel`. `revolute`, `continuous` and `prismatic` joints are
/// the robot's joints; `fixed` joints are merged into their parent link (mass,
/// centre of mass and inertia combined with the parallel-axis theorem and
/// rotated into the parent's frame); `floating` and `planar` joints on the
/// chain, mimic joints and closed loops are errors. Gravity is (0, 0, −9.81)
/// in the base link's frame (URDF has none).

#include <string>
#include <string_view>

#include "dynkern/robot/robot.hpp"

namespace dynkern {

/// Which chain of a URDF tree becomes the robot.
struct ChainSelection {
  /// The base link (the fixed frame 0); empty: the URDF's root link.
  std::string base_link;
  /// The last link of the chain; empty: follow the tree from the base as long
  /// as exactly one branch holds movable joints and stop where none does —
  /// the single chain from the base to the one leaf reached through movable
  /// joints. Where two or more branches hold movable joints the choice is an
  /// error listing the candidate tips.
  std::string tip_link;

  /// Whether neither link is chosen.
  bool empty() const { return base_link.empty() && tip_link.empty(); }
};

/// Reads the chain `selection` of a URDF text. The links on the chain, and
/// the subtrees hanging off them through fixed joints only, are merged into
/// the movable links that carry them; subtrees hanging off through a movable
/// joint are not part of the chain (as with KDL's Tree::getChain), nor is
/// anything inboard of the first movable joint. Joint limits (`<limit>`:
/// lower/upper kept when lower < upper, velocity and effort when > 0),
/// damping and friction (`<dynamics>`) are read where present. Mass
/// properties are not checked here (`RobotModel::check_physical` does that
/// before simulating), so identified lumped parameters load too. Throws
/// `DataError` starting with `source` and naming the element: not valid XML
/// (with line and column), not a valid URDF (urdfdom's message), a closed
/// loop, an unknown base or tip, a tip not below the base, an ambiguous tip,
/// a chain without movable joints, an unsupported joint type or a mimic joint
/// on the chain, and the `RobotModel` rules (non-finite numbers, zero axis).
RobotModel parse_robot_urdf(std::string_view text, std::string_view source = "robot file",
                            const ChainSelection& selection = {});

/// Reads and parses a URDF file; `IoError` when it cannot be read.
RobotModel load_robot_urdf(const std::string& path, const ChainSelection& selection = {});

/// The robot as URDF text (`<robot name="…">`): a base link, then per joint a
/// `<joint>` (origin xyz/rpy, axis, `<limit>`, `<dynamics>`) and its child
/// `<link>` with the `<inertial>` (origin at the centre of mass, rpy 0).
/// Doubles are written in the shortest form that reads back exactly; rotations
/// go through rpy (and urdfdom's quaternion), so a re-read robot agrees to
/// rounding (~1e-16), not bit for bit. A revolute joint without position
/// limits is written as `continuous`; absent velocity or effort limits as 0
/// (read back as absent); a non-zero offset as an XML comment (URDF has
/// none); the torque scale not at all. Throws `InvalidArgument` when gravity
/// is not (0, 0, −9.81) or a link has no centre of mass (mass 0 with a
/// first moment, from `with_parameters`).
std::string robot_to_urdf(const RobotModel& robot, std::string_view name = "dynkern_robot");

/// Writes `robot_to_urdf(robot)` to `path` atomically (`AtomicOutputFile`).
void save_robot_urdf(const std::string& path, const RobotModel& robot);

}  // namespace dynkern
