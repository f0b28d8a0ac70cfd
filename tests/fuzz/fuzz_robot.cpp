// libFuzzer target of the robot JSON reader (parse_robot_json). Contract
// checked: a robot or a DataError — any other exception, crash, stack
// overflow (deep nesting), leak or sanitizer report is a bug. A robot that
// parses must have 1 ... kMaxJoints links, round-trip through robot_to_json
// to the same file, and give torques for one state (finite or not: huge
// finite parameters may overflow; that is reported by `dynkern simulate`).
// Seed corpus: tests/fuzz/corpus/robot/.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot_json.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  dynkern::set_num_threads(1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const dynkern::RobotModel robot = dynkern::parse_robot_json(text, "fuzz");
    const int n = robot.dof();
    if (n < 1 || n > dynkern::kMaxJoints) std::abort();
    const std::string json = dynkern::robot_to_json(robot);
    if (dynkern::robot_to_json(dynkern::parse_robot_json(json, "fuzz")) != json) std::abort();  // round trip
    std::vector<double> q(static_cast<std::size_t>(n), 0.5), qd(q), qdd(q), tau(q);
    dynkern::RneaWorkspace ws(robot);
    dynkern::rnea(robot, ws, q.data(), qd.data(), qdd.data(), tau.data());
  } catch (const dynkern::DataError&) {
  }
  return 0;
}
