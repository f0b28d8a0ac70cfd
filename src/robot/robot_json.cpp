#include "dynkern/robot/robot_json.hpp"

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/paths.hpp"
#include "io/json_depth.hpp"
#include "robot/chain.hpp"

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

// Field access of one JSON object, errors prefixed with `where`.
class ObjectReader {
 public:
  ObjectReader(const Reader& r, const Json& j, std::string where) : r_(r), j_(j), where_(std::move(where)) {}

  const Json& required(const char* field) const {
    const auto it = j_.find(field);
    if (it == j_.end()) r_.fail(where_, std::string("missing field '") + field + "'");
    return *it;
  }
  double number(const char* field) const { return r_.number(required(field), where_ + ": " + field); }
  double number_or(const char* field, double fallback) const {
    const auto it = j_.find(field);
    return it == j_.end() ? fallback : r_.number(*it, where_ + ": " + field);
  }
  std::optional<double> optional_number(const char* field) const {
    const auto it = j_.find(field);
    if (it == j_.end()) return std::nullopt;
    return r_.number(*it, where_ + ": " + field);
  }
  Eigen::Vector3d vector3(const Json& v, const char* field) const {
    Eigen::Vector3d out;
    r_.numbers(v, where_ + ": " + field, 3, out.data());
    return out;
  }
  std::string string_or(const char* field, std::string fallback) const {
    const auto it = j_.find(field);
    if (it == j_.end()) return fallback;
    if (!it->is_string()) r_.fail(where_ + ": " + field, "expected a string, got " + Reader::describe(*it));
    return it->get<std::string>();
  }
  Eigen::Matrix3d matrix3(const char* field) const {
    const Json& m = required(field);
    const std::string at = where_ + ": " + field;
    if (!m.is_array() || m.size() != 3) r_.fail(at, "expected a 3 x 3 array of numbers, got " + Reader::describe(m));
    Eigen::Matrix3d out;
    for (int row = 0; row < 3; ++row) {
      const Json& jr = m[static_cast<std::size_t>(row)];
      if (!jr.is_array() || jr.size() != 3) {
        r_.fail(at, "expected a 3 x 3 array of numbers, got row " + std::to_string(row + 1) + " = " + Reader::describe(jr));
      }
      for (int col = 0; col < 3; ++col) out(row, col) = r_.number(jr[static_cast<std::size_t>(col)], at);
    }
    return out;
  }
  const Reader& reader() const { return r_; }
  const std::string& where() const { return where_; }

 private:
  const Reader& r_;
  const Json& j_;
  std::string where_;
};

LinkParameters read_link(const Reader& r, const Json& j, int index) {
  const std::string where = "link " + std::to_string(index);
  if (!j.is_object()) r.fail(where, "expected an object, got " + Reader::describe(j));
  r.check_fields(j, where, {"a", "alpha", "d", "theta_offset", "mass", "com", "inertia", "viscous", "coulomb"});
  const ObjectReader o(r, j, where);
  LinkParameters link;
  link.a = o.number("a");
  link.alpha = o.number("alpha");
  link.d = o.number("d");
  link.theta_offset = o.number_or("theta_offset", 0.0);
  link.mass = o.number("mass");
  link.com = o.vector3(o.required("com"), "com");
  link.inertia = o.matrix3("inertia");
  link.viscous = o.number_or("viscous", 0.0);
  link.coulomb = o.number_or("coulomb", 0.0);
  return link;
}

JointType read_joint_type(const ObjectReader& o) {
  const Json& t = o.required("type");
  for (JointType type : {JointType::Revolute, JointType::Continuous, JointType::Prismatic}) {
    if (t.is_string() && t.get<std::string>() == joint_type_name(type)) return type;
  }
  o.reader().fail(o.where() + ": type", "expected \"revolute\", \"continuous\" or \"prismatic\", got " + Reader::describe(t));
}

// A joint, and link standard parameters when the file gives them instead of
// mass, com and inertia (written for robots of an identified π).
Joint read_joint(const Reader& r, const Json& j, int index, std::optional<std::array<double, kLinkParameters>>& pi) {
  const std::string where = "joint " + std::to_string(index);
  if (!j.is_object()) r.fail(where, "expected an object, got " + Reader::describe(j));
  r.check_fields(j, where, {"name", "link", "type", "origin", "axis", "lower", "upper", "velocity", "effort", "viscous",
                            "coulomb", "offset", "mass", "com", "inertia", "parameters"});
  const ObjectReader o(r, j, where);
  Joint joint;
  joint.name = o.string_or("name", "");
  joint.link = o.string_or("link", "");
  joint.type = read_joint_type(o);
  if (const auto it = j.find("origin"); it != j.end()) {
    if (!it->is_object()) r.fail(where + ": origin", "expected an object {\"xyz\": [...], \"rpy\": [...]}, got " + Reader::describe(*it));
    r.check_fields(*it, where + ": origin", {"xyz", "rpy"});
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
    if (const auto x = it->find("xyz"); x != it->end()) xyz = o.vector3(*x, "origin: xyz");
    if (const auto a = it->find("rpy"); a != it->end()) rpy = o.vector3(*a, "origin: rpy");
    joint.origin = Pose::from_xyz_rpy(xyz, rpy);
  }
  joint.axis = o.vector3(o.required("axis"), "axis");
  joint.limits.lower = o.optional_number("lower");
  joint.limits.upper = o.optional_number("upper");
  if (joint.limits.lower.has_value() != joint.limits.upper.has_value()) {
    r.fail(where, "expected both 'lower' and 'upper' or neither");
  }
  joint.limits.velocity = o.optional_number("velocity");
  joint.limits.effort = o.optional_number("effort");
  joint.viscous = o.number_or("viscous", 0.0);
  joint.coulomb = o.number_or("coulomb", 0.0);
  joint.offset = o.number_or("offset", 0.0);
  if (const auto it = j.find("parameters"); it != j.end()) {
    for (const char* f : {"mass", "com", "inertia"}) {
      if (j.contains(f)) r.fail(where, std::string("expected either 'parameters' or mass, com and inertia, got '") + f + "' too");
    }
    pi.emplace();
    r.numbers(*it, where + ": parameters", kLinkParameters, pi->data());
    return joint;
  }
  joint.inertial.mass = o.number("mass");
  joint.inertial.com = o.vector3(o.required("com"), "com");
  joint.inertial.inertia = o.matrix3("inertia");
  return joint;
}

// The robot of the "links" (DH) or the "joints" (general) array.
RobotModel read_chain(const Reader& r, const Json& j, const Eigen::Vector3d& gravity) {
  const auto links_it = j.find("links");
  const auto joints_it = j.find("joints");
  if (links_it != j.end() && joints_it != j.end()) r.fail("", "expected either 'links' (DH) or 'joints', got both");
  if (links_it == j.end() && joints_it == j.end()) r.fail("", "missing field 'links' (DH parameters) or 'joints'");
  const bool dh = links_it != j.end();
  const Json& list = dh ? *links_it : *joints_it;
  if (!list.is_array() || list.empty()) {
    r.fail(dh ? "links" : "joints", std::string("expected a non-empty array of ") + (dh ? "link" : "joint") +
                                        " objects, got " + Reader::describe(list));
  }
  if (list.size() > static_cast<std::size_t>(kMaxJoints)) {
    r.fail(dh ? "links" : "joints", "at most " + std::to_string(kMaxJoints) + " " + (dh ? "links" : "joints") +
                                        " are supported, got " + std::to_string(list.size()));
  }
  if (dh) {
    std::vector<LinkParameters> links;
    for (std::size_t i = 0; i < list.size(); ++i) links.push_back(read_link(r, list[i], static_cast<int>(i) + 1));
    if (j.contains("base")) r.fail("base", "only with 'joints' (a DH robot's base is frame 0)");
    return RobotModel(std::move(links), gravity);
  }
  std::vector<Joint> joints;
  std::vector<std::optional<std::array<double, kLinkParameters>>> given(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) joints.push_back(read_joint(r, list[i], static_cast<int>(i) + 1, given[i]));
  RobotModel robot(std::move(joints), gravity, InertialCheck::None);
  robot.set_base_link(ObjectReader(r, j, "").string_or("base", "base"));
  bool any = false;
  Vector pi = robot.parameters();
  for (std::size_t i = 0; i < given.size(); ++i) {
    if (!given[i]) continue;
    any = true;
    for (int k = 0; k < kLinkParameters; ++k) pi(kLinkParameters * static_cast<Index>(i) + k) = (*given[i])[static_cast<std::size_t>(k)];
  }
  return any ? robot.with_parameters(pi) : robot;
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
  r.check_fields(j, "", {"base", "gravity", "joints", "links", "torque_scale", "torque_scale_friction"});

  Eigen::Vector3d gravity = RobotModel::standard_gravity();
  if (const auto it = j.find("gravity"); it != j.end()) r.numbers(*it, "gravity", 3, gravity.data());

  try {
    RobotModel robot = read_chain(r, j, gravity);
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
  return parse_robot_json(detail::read_text_file(path), path);
}

namespace {

// One line per link or joint, arrays inline: readable and diff-friendly.
// Numbers are formatted by nlohmann (shortest representation that round-trips).
std::string num(double v) { return Json(v).dump(); }

std::string vec(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

std::string vec3(const Eigen::Vector3d& v) { return vec(v.data(), 3); }

std::string mat3(const Eigen::Matrix3d& m) {
  std::string s = "[";
  for (int r = 0; r < 3; ++r) {
    const double row[3] = {m(r, 0), m(r, 1), m(r, 2)};
    s += (r ? ", " : "") + vec(row, 3);
  }
  return s + "]";
}

std::string dh_link_json(const LinkParameters& l) {
  return "{\"a\": " + num(l.a) + ", \"alpha\": " + num(l.alpha) + ", \"d\": " + num(l.d) +
         ", \"theta_offset\": " + num(l.theta_offset) + ", \"mass\": " + num(l.mass) + ", \"com\": " + vec3(l.com) +
         ", \"inertia\": " + mat3(l.inertia) + ", \"viscous\": " + num(l.viscous) + ", \"coulomb\": " + num(l.coulomb) +
         "}";
}

// The link's mass properties: mass, com and inertia when they give exactly
// the model's standard parameters, otherwise the parameters themselves.
std::string inertial_json(const Joint& j, const RneaJointConstants& k) {
  const Inertial& in = j.inertial;
  const double model[kLinkParameters] = {k.mass, k.hx, k.hy, k.hz, k.ixx, k.ixy, k.ixz, k.iyy, k.iyz, k.izz};
  double derived[kLinkParameters];
  detail::standard_parameters(in, derived);
  bool exact = in.com.allFinite() && in.inertia.allFinite();
  for (int p = 0; p < kLinkParameters && exact; ++p) exact = derived[p] == model[p];
  if (!exact) return ", \"parameters\": " + vec(model, kLinkParameters) + "}";
  return ", \"mass\": " + num(in.mass) + ", \"com\": " + vec3(in.com) + ", \"inertia\": " + mat3(in.inertia) + "}";
}

std::string joint_json(const Joint& j, const RneaJointConstants& k) {
  std::string s = "{\"name\": " + Json(j.name).dump() + ", \"link\": " + Json(j.link).dump() + ", \"type\": \"" +
                  joint_type_name(j.type) + "\", \"origin\": {\"xyz\": " + vec3(j.origin.translation()) +
                  ", \"rpy\": " + vec3(j.origin.rpy()) + "}, \"axis\": " + vec3(j.axis);
  const JointLimits& l = j.limits;
  for (const auto& [value, name] : {std::pair{l.lower, "lower"}, std::pair{l.upper, "upper"},
                                    std::pair{l.velocity, "velocity"}, std::pair{l.effort, "effort"}}) {
    if (value.has_value()) s += ", \"" + std::string(name) + "\": " + num(*value);
  }
  s += ", \"viscous\": " + num(j.viscous) + ", \"coulomb\": " + num(j.coulomb);
  if (j.offset != 0.0) s += ", \"offset\": " + num(j.offset);
  return s + inertial_json(j, k);
}

}  // namespace

std::string robot_to_json(const RobotModel& robot) {
  std::string out = "{\n";
  out += "  \"gravity\": " + vec3(robot.gravity()) + ",\n";
  if (robot.is_dh()) {
    out += "  \"links\": [\n";
    for (int i = 0; i < robot.dof(); ++i) {
      out += "    " + dh_link_json(robot.link(i)) + (i + 1 < robot.dof() ? ",\n" : "\n");
    }
  } else {
    out += "  \"base\": " + Json(robot.base_link()).dump() + ",\n  \"joints\": [\n";
    for (int i = 0; i < robot.dof(); ++i) {
      out += "    " + joint_json(robot.joint(i), robot.joint_constants(i)) + (i + 1 < robot.dof() ? ",\n" : "\n");
    }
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
  detail::write_text_file(path, robot_to_json(robot));
}

}  // namespace dynkern
