#pragma once
/// \file
/// Robot files of either format (docs/robot.md, "Robot files"): dynkern's
/// JSON (`robot_json.hpp`) or URDF (`robot_urdf.hpp`), told apart by content.
/// Every command that reads a robot goes through `load_robot`.

#include <string>
#include <string_view>

#include "dynkern/robot/robot.hpp"
#include "dynkern/robot/robot_urdf.hpp"

namespace dynkern {

/// The two robot file formats.
enum class RobotFormat {
  Json,  ///< dynkern's JSON (DH "links" or general "joints")
  Urdf,  ///< URDF (XML)
};

/// The format of a robot file's text, by its first character after white
/// space and a UTF-8 byte-order mark: '{' JSON, '<' URDF (XML). Throws
/// `DataError` starting with `source` for anything else (or empty text).
RobotFormat detect_robot_format(std::string_view text, std::string_view source);

/// Reads a robot file of either format (detected by content, whatever the
/// extension). `selection` picks the chain of a URDF tree; it must be empty
/// for a JSON file (`DataError` otherwise). `IoError` when the file cannot
/// be read; `DataError` naming the file for bad content.
RobotModel load_robot(const std::string& path, const ChainSelection& selection = {});

/// Writes the robot as URDF when `path` ends in ".urdf" (case-insensitive;
/// see `robot_to_urdf` for what URDF cannot hold), as JSON otherwise;
/// atomically.
void save_robot(const std::string& path, const RobotModel& robot);

/// Whether `save_robot` writes `path` as URDF.
bool is_urdf_path(std::string_view path);

}  // namespace dynkern
