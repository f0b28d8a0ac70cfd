#include "dynkern/robot/robot_file.hpp"

#include <cctype>
#include <fstream>
#include <sstream>

#include "dynkern/core/error.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/paths.hpp"
#include "dynkern/robot/robot_json.hpp"
#include "robot/chain.hpp"

namespace dynkern {

RobotFormat detect_robot_format(std::string_view text, std::string_view source) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  const auto first = text.find_first_not_of(" \t\r\n");
  // '[' too: JSON that is not an object, refused by the JSON reader with its reason.
  if (first != std::string_view::npos && (text[first] == '{' || text[first] == '[')) return RobotFormat::Json;
  if (first != std::string_view::npos && text[first] == '<') return RobotFormat::Urdf;
  throw DataError(std::string(source) + ": expected a dynkern JSON robot ('{') or a URDF file ('<'), got " +
                  (first == std::string_view::npos ? std::string("an empty file")
                                                   : "'" + std::string(text.substr(first, 12)) + "...'"));
}

std::string detail::read_text_file(const std::string& path) {
  require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot read '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw IoError("cannot read '" + path + "'");
  return text.str();
}

void detail::write_text_file(const std::string& path, const std::string& text) {
  AtomicOutputFile file(path);
  file.stream() << text;
  file.commit();
}

RobotModel load_robot(const std::string& path, const ChainSelection& selection) {
  const std::string text = detail::read_text_file(path);
  if (detect_robot_format(text, path) == RobotFormat::Urdf) return parse_robot_urdf(text, path, selection);
  if (!selection.empty()) {
    throw DataError(path + ": a base or tip link selects a chain of a URDF file; this is a dynkern JSON robot");
  }
  return parse_robot_json(text, path);
}

bool is_urdf_path(std::string_view path) {
  if (path.size() < 5) return false;
  std::string ext(path.substr(path.size() - 5));
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".urdf";
}

void save_robot(const std::string& path, const RobotModel& robot) {
  if (is_urdf_path(path)) {
    save_robot_urdf(path, robot);
  } else {
    save_robot_json(path, robot);
  }
}

}  // namespace dynkern
