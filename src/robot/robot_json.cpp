#include "dynkern/robot/robot_json.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/paths.hpp"
#include "io/json_depth.hpp"

namespace dynkern {

namespace {

using Json = nlohmann::json;

// Errors carry the source name in front of the "<where>: <what>" message.
class Reader {
 public:
  explicit Reader(std::string_view source) : source_(source) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw DataError(source_ + ": " + (where.empty() ? "" : where + ": ") + what);
  }

  static std::string describe(const Json& v) {
    std::string s = v.dump();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return s;
  }

  double number(const Json& v, const std::string& where) const {
    if (!v.is_number()) fail(where, "expected a number, got " + describe(v));
    return v.get<double>();
  }

  void numbers(const Json& v, const std::string& where, std::size_t count, double* out) const {
    if (!v.is_array() || v.size() != count) {
      fail(where, "expected an array of " + std::to_string(count) + " numbers, got " + describe(v));
    }
    for (std::size_t i = 0; i < count; ++i) out[i] = number(v[i], where);
  }

  void check_fields(const Json& object, const std::string& where, const std::set<std::string>& allowed) const {
    for (auto it = object.begin(); it != object.end(); ++it) {
      if (allowed.count(it.key()) == 0) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(where, "unknown field '" + it.key() + "' (expected " + list + ")");
      }
    }
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

LinkParameters read_link(const Reader& r, const Json& j, int index) {
  const std::string where = "link " + std::to_string(index);
  if (!j.is_object()) r.fail(where, "expected an object, got " + Reader::describe(j));
  r.check_fields(j, where, {"a", "alpha", "d", "theta_offset", "mass", "com", "inertia", "viscous", "coulomb"});
  auto required = [&](const char* field) -> const Json& {
    const auto it = j.find(field);
    if (it == j.end()) r.fail(where, std::string("missing field '") + field + "'");
    return *it;
  };
  auto optional_number = [&](const char* field, double fallback) {
    const auto it = j.find(field);
    return it == j.end() ? fallback : r.number(*it, where + ": " + field);
  };
  LinkParameters link;
  link.a = r.number(required("a"), where + ": a");
  link.alpha = r.number(required("alpha"), where + ": alpha");
  link.d = r.number(required("d"), where + ": d");
  link.theta_offset = optional_number("theta_offset", 0.0);
  link.mass = r.number(required("mass"), where + ": mass");
  r.numbers(required("com"), where + ": com", 3, link.com.data());
  const Json& inertia = required("inertia");
  if (!inertia.is_array() || inertia.size() != 3) {
    r.fail(where + ": inertia", "expected a 3 x 3 array of numbers, got " + Reader::describe(inertia));
  }
  for (int row = 0; row < 3; ++row) {
    const Json& jr = inertia[static_cast<std::size_t>(row)];
    if (!jr.is_array() || jr.size() != 3) {
      r.fail(where + ": inertia", "expected a 3 x 3 array of numbers, got row " + std::to_string(row + 1) + " = " +
                                      Reader::describe(jr));
    }
    for (int col = 0; col < 3; ++col) link.inertia(row, col) = r.number(jr[static_cast<std::size_t>(col)], where + ": inertia");
  }
  link.viscous = optional_number("viscous", 0.0);
  link.coulomb = optional_number("coulomb", 0.0);
  return link;
}

}  // namespace

RobotModel parse_robot_json(std::string_view text, std::string_view source) {
  const Reader r(source);
  if (detail::json_depth(text) > kMaxJsonDepth) {
    r.fail("", "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels (not a robot file)");
  }
  if (const std::string_view tiny = detail::json_underflow(text); !tiny.empty()) {
    r.fail("", number_error(NumberParse::Underflow, tiny));
  }
  Json j;
  try {
    j = Json::parse(text.begin(), text.end());
  } catch (const Json::exception& e) {  // syntax errors, number overflow
    std::string what = e.what();
    const auto bracket = what.find("] ");
    if (what.starts_with("[json.exception") && bracket != std::string::npos) what = what.substr(bracket + 2);
    r.fail("", "not valid JSON: " + what);
  }
  if (!j.is_object()) r.fail("", "expected a JSON object with a 'links' array, got " + Reader::describe(j));
  r.check_fields(j, "", {"gravity", "links", "torque_scale", "torque_scale_friction"});

  Eigen::Vector3d gravity = RobotModel::standard_gravity();
  if (const auto it = j.find("gravity"); it != j.end()) r.numbers(*it, "gravity", 3, gravity.data());

  const auto links_it = j.find("links");
  if (links_it == j.end()) r.fail("", "missing field 'links'");
  if (!links_it->is_array() || links_it->empty()) {
    r.fail("links", "expected a non-empty array of link objects, got " + Reader::describe(*links_it));
  }
  if (links_it->size() > static_cast<std::size_t>(kMaxJoints)) {
    r.fail("links", "at most " + std::to_string(kMaxJoints) + " links are supported, got " + std::to_string(links_it->size()));
  }
  std::vector<LinkParameters> links;
  for (std::size_t i = 0; i < links_it->size(); ++i) links.push_back(read_link(r, (*links_it)[i], static_cast<int>(i) + 1));

  try {
    RobotModel robot(std::move(links), gravity);
    const auto scale_it = j.find("torque_scale");
    const auto friction_it = j.find("torque_scale_friction");
    std::optional<bool> with_friction;
    if (friction_it != j.end()) {
      if (!friction_it->is_boolean()) r.fail("torque_scale_friction", "expected true or false, got " + Reader::describe(*friction_it));
      if (scale_it == j.end()) r.fail("torque_scale_friction", "given without 'torque_scale'");
      with_friction = friction_it->get<bool>();
    }
    if (scale_it != j.end()) {
      const std::size_t n = static_cast<std::size_t>(robot.dof());
      if (!scale_it->is_array() || scale_it->size() != n) {
        r.fail("torque_scale", "expected an array of " + std::to_string(n) + " numbers (one per link), got " +
                                   Reader::describe(*scale_it));
      }
      std::vector<double> scale(n);
      r.numbers(*scale_it, "torque_scale", n, scale.data());
      robot.set_torque_scale(std::move(scale), with_friction);
    }
    return robot;
  } catch (const DataError&) {
    throw;
  } catch (const InvalidArgument& e) {
    throw DataError(r.source() + ": " + e.what());
  }
}

RobotModel load_robot_json(const std::string& path) {
  require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot read '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw IoError("cannot read '" + path + "'");
  return parse_robot_json(text.str(), path);
}

std::string robot_to_json(const RobotModel& robot) {
  // One line per link, arrays inline: readable and diff-friendly. Numbers are
  // formatted by nlohmann (shortest representation that round-trips).
  auto num = [](double v) { return Json(v).dump(); };
  auto vec = [&](const double* v, int n) {
    std::string s = "[";
    for (int i = 0; i < n; ++i) s += (i ? ", " : "") + num(v[i]);
    return s + "]";
  };
  std::string out = "{\n";
  const Eigen::Vector3d& g = robot.gravity();
  out += "  \"gravity\": " + vec(g.data(), 3) + ",\n  \"links\": [\n";
  for (int i = 0; i < robot.dof(); ++i) {
    const LinkParameters& l = robot.link(i);
    double rows[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) rows[r][c] = l.inertia(r, c);
    out += "    {\"a\": " + num(l.a) + ", \"alpha\": " + num(l.alpha) + ", \"d\": " + num(l.d) +
           ", \"theta_offset\": " + num(l.theta_offset) + ", \"mass\": " + num(l.mass) +
           ", \"com\": " + vec(l.com.data(), 3) + ", \"inertia\": [" + vec(rows[0], 3) + ", " + vec(rows[1], 3) +
           ", " + vec(rows[2], 3) + "], \"viscous\": " + num(l.viscous) + ", \"coulomb\": " + num(l.coulomb) + "}";
    out += i + 1 < robot.dof() ? ",\n" : "\n";
  }
  out += "  ]";
  if (robot.has_torque_scale()) {
    out += ",\n  \"torque_scale\": " + vec(robot.torque_scale().data(), robot.dof());
    if (robot.torque_scale_friction().has_value()) {
      out += std::string(",\n  \"torque_scale_friction\": ") + (*robot.torque_scale_friction() ? "true" : "false");
    }
  }
  return out + "\n}\n";
}

void save_robot_json(const std::string& path, const RobotModel& robot) {
  const std::string text = robot_to_json(robot);
  AtomicOutputFile file(path);
  file.stream() << text;
  file.commit();
}

}  // namespace dynkern
