// Robot files: round trip, defaults, and one error per validation rule,
// each naming the link and the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "dynkern/core/error.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot_json.hpp"
#include "dynkern/robot/robot_urdf.hpp"
#include "robot/random_chain.hpp"

namespace {

using dynkern::RobotModel;
using Json = nlohmann::json;

// A valid two-link robot file, written out by hand.
Json valid_robot() {
  return Json::parse(R"({
    "gravity": [0, 0, -9.81],
    "links": [
      {"a": 0.3, "alpha": 1.5707963267948966, "d": 0.1, "theta_offset": 0.2, "mass": 2.0,
       "com": [-0.1, 0.0, 0.02],
       "inertia": [[0.02, 0.001, 0.0], [0.001, 0.03, 0.002], [0.0, 0.002, 0.025]],
       "viscous": 0.3, "coulomb": 0.4},
      {"a": 0.25, "alpha": 0.0, "d": 0.0, "theta_offset": 0.0, "mass": 1.0,
       "com": [-0.12, 0.01, 0.0],
       "inertia": [[0.01, 0.0, 0.0], [0.0, 0.012, 0.0], [0.0, 0.0, 0.015]],
       "viscous": 0.1, "coulomb": 0.2}
    ]})");
}

std::string error_of(const Json& j) {
  try {
    dynkern::parse_robot_json(j.dump(), "robot.json");
  } catch (const dynkern::DataError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RobotJson, ParsesEveryField) {
  const RobotModel robot = dynkern::parse_robot_json(valid_robot().dump(), "robot.json");
  ASSERT_EQ(robot.dof(), 2);
  const auto& l = robot.link(0);
  EXPECT_EQ(l.a, 0.3);
  EXPECT_EQ(l.alpha, 1.5707963267948966);
  EXPECT_EQ(l.d, 0.1);
  EXPECT_EQ(l.theta_offset, 0.2);
  EXPECT_EQ(l.mass, 2.0);
  EXPECT_EQ(l.com, Eigen::Vector3d(-0.1, 0.0, 0.02));
  EXPECT_EQ(l.inertia(0, 1), 0.001);
  EXPECT_EQ(l.inertia(2, 1), 0.002);
  EXPECT_EQ(l.inertia(2, 2), 0.025);
  EXPECT_EQ(l.viscous, 0.3);
  EXPECT_EQ(l.coulomb, 0.4);
  EXPECT_EQ(robot.gravity(), Eigen::Vector3d(0, 0, -9.81));
  EXPECT_FALSE(robot.has_torque_scale());
}

TEST(RobotJson, OptionalFieldsDefault) {
  Json j = valid_robot();
  j.erase("gravity");
  for (auto& link : j["links"]) {
    link.erase("theta_offset");
    link.erase("viscous");
    link.erase("coulomb");
  }
  const RobotModel robot = dynkern::parse_robot_json(j.dump());
  EXPECT_EQ(robot.gravity(), RobotModel::standard_gravity());
  EXPECT_EQ(robot.link(0).theta_offset, 0.0);
  EXPECT_EQ(robot.link(1).viscous, 0.0);
  EXPECT_EQ(robot.link(1).coulomb, 0.0);
}

TEST(RobotJson, RoundTripIsBitExact) {
  RobotModel robot = dynkern::random_robot(7, 11);
  robot.set_torque_scale({1.5, 2.25, 3.0000000000000004, 0.1, 7, 8, 1e-3}, true);
  const std::string text = dynkern::robot_to_json(robot);
  const RobotModel back = dynkern::parse_robot_json(text);
  ASSERT_EQ(back.dof(), 7);
  for (int i = 0; i < 7; ++i) {
    const auto &a = robot.link(i), &b = back.link(i);
    EXPECT_EQ(a.a, b.a);
    EXPECT_EQ(a.alpha, b.alpha);
    EXPECT_EQ(a.d, b.d);
    EXPECT_EQ(a.theta_offset, b.theta_offset);
    EXPECT_EQ(a.mass, b.mass);
    EXPECT_EQ(a.com, b.com);
    EXPECT_EQ(a.inertia, b.inertia);
    EXPECT_EQ(a.viscous, b.viscous);
    EXPECT_EQ(a.coulomb, b.coulomb);
  }
  EXPECT_EQ(back.torque_scale(), robot.torque_scale());
  EXPECT_EQ(back.torque_scale_friction(), std::optional<bool>(true));
  EXPECT_EQ(dynkern::robot_to_json(back), text);
  // The same dynamics, bit for bit.
  dynkern::RneaWorkspace ws(robot);
  Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(7, -2, 2), tau_a(7), tau_b(7);
  dynkern::rnea(robot, ws, q, q, q, tau_a);
  dynkern::rnea(back, ws, q, q, q, tau_b);
  EXPECT_EQ(tau_a, tau_b);
}

// A general chain written by hand: every field of a joint.
Json valid_chain() {
  return Json::parse(R"({
    "base": "world",
    "joints": [
      {"name": "shoulder", "link": "upper", "type": "revolute", "origin": {"xyz": [0, 0, 0.3], "rpy": [0, 0.5, 0]},
       "axis": [0, 0, 1], "lower": -2, "upper": 2.5, "velocity": 2.2, "effort": 80, "viscous": 0.3, "coulomb": 0.4,
       "mass": 2.0, "com": [0.1, 0.0, 0.02], "inertia": [[0.02, 0.001, 0.0], [0.001, 0.03, 0.002], [0.0, 0.002, 0.025]]},
      {"type": "prismatic", "axis": [1, 0, 0], "mass": 1.0, "com": [0, 0, 0],
       "inertia": [[0.01, 0.0, 0.0], [0.0, 0.012, 0.0], [0.0, 0.0, 0.015]]}
    ]})");
}

void expect_same_chain(const RobotModel& a, const RobotModel& b) {
  ASSERT_EQ(a.dof(), b.dof());
  EXPECT_EQ(a.base_link(), b.base_link());
  for (int i = 0; i < a.dof(); ++i) {
    const dynkern::Joint &x = a.joint(i), &y = b.joint(i);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.link, y.link);
    EXPECT_EQ(x.type, y.type);
    EXPECT_EQ(x.origin.translation(), y.origin.translation());
    EXPECT_EQ(x.origin.rpy(), y.origin.rpy());
    EXPECT_EQ(x.origin.rotation(), y.origin.rotation());
    EXPECT_EQ(x.axis, y.axis);
    EXPECT_EQ(x.limits.lower, y.limits.lower);
    EXPECT_EQ(x.limits.upper, y.limits.upper);
    EXPECT_EQ(x.limits.velocity, y.limits.velocity);
    EXPECT_EQ(x.limits.effort, y.limits.effort);
    EXPECT_EQ(x.viscous, y.viscous);
    EXPECT_EQ(x.coulomb, y.coulomb);
    EXPECT_EQ(x.offset, y.offset);
    EXPECT_EQ(x.inertial.mass, y.inertial.mass);
    EXPECT_EQ(x.inertial.com, y.inertial.com);
    EXPECT_EQ(x.inertial.inertia, y.inertial.inertia);
  }
  EXPECT_EQ(a.parameters(), b.parameters());
}

TEST(RobotJson, ParsesGeneralJoints) {
  const RobotModel robot = dynkern::parse_robot_json(valid_chain().dump(), "chain.json");
  ASSERT_EQ(robot.dof(), 2);
  EXPECT_FALSE(robot.is_dh());
  EXPECT_EQ(robot.base_link(), "world");
  const dynkern::Joint& j = robot.joint(0);
  EXPECT_EQ(j.name, "shoulder");
  EXPECT_EQ(j.link, "upper");
  EXPECT_EQ(j.type, dynkern::JointType::Revolute);
  EXPECT_EQ(j.origin.translation(), Eigen::Vector3d(0, 0, 0.3));
  EXPECT_LE((j.origin.rotation() - dynkern::test::rpy_matrix({0, 0.5, 0})).norm(), 1e-15);
  EXPECT_EQ(j.limits.lower, -2.0);
  EXPECT_EQ(j.limits.upper, 2.5);
  EXPECT_EQ(j.limits.velocity, 2.2);
  EXPECT_EQ(j.limits.effort, 80.0);
  EXPECT_EQ(j.viscous, 0.3);
  EXPECT_EQ(j.inertial.inertia(1, 2), 0.002);
  const dynkern::Joint& p = robot.joint(1);  // defaults
  EXPECT_EQ(p.type, dynkern::JointType::Prismatic);
  EXPECT_EQ(p.origin.rotation(), Eigen::Matrix3d::Identity());
  EXPECT_FALSE(p.limits.has_position());
  EXPECT_FALSE(p.limits.velocity.has_value());
  EXPECT_EQ(p.coulomb, 0.0);
  EXPECT_EQ(p.offset, 0.0);
}

TEST(RobotJson, GeneralChainRoundTripIsBitExact) {
  RobotModel robot = dynkern::test::random_chain(7, 12);
  robot.set_base_link("table");
  robot.set_torque_scale({1, 2, 3, 4, 5, 6, 7}, false);
  const std::string text = dynkern::robot_to_json(robot);
  const RobotModel back = dynkern::parse_robot_json(text);
  expect_same_chain(robot, back);
  EXPECT_EQ(back.torque_scale(), robot.torque_scale());
  EXPECT_EQ(dynkern::robot_to_json(back), text);
  // Identified robots keep their offsets (and any signs) too.
  Eigen::VectorXd pi = robot.parameters();
  pi(70) = -0.5;  // viscous of joint 1
  pi(72) = 0.25;  // offset of joint 1
  pi(0) = -1.0;   // a negative mass loads: only simulation checks it
  const RobotModel lumped = robot.with_parameters(pi);
  expect_same_chain(lumped, dynkern::parse_robot_json(dynkern::robot_to_json(lumped)));
}

TEST(RobotJson, UrdfRobotAsJsonLoadsBitForBit) {
  // One rpy → matrix routine serves both readers: URDF → JSON → robot is
  // exactly the URDF's robot.
  const dynkern::test::UrdfChain c = dynkern::test::random_urdf_chain(6, 13);
  const RobotModel urdf = dynkern::parse_robot_urdf(c.text);
  expect_same_chain(urdf, dynkern::parse_robot_json(dynkern::robot_to_json(urdf)));
}

TEST(RobotJson, RejectsBadJointsNamingJointAndField) {
  const std::pair<void (*)(Json&), const char*> cases[] = {
      {[](Json& j) { j["joints"][0]["type"] = "fixed"; },
       "chain.json: joint 1: type: expected \"revolute\", \"continuous\" or \"prismatic\", got \"fixed\""},
      {[](Json& j) { j["joints"][1].erase("axis"); }, "chain.json: joint 2: missing field 'axis'"},
      {[](Json& j) { j["joints"][1]["axis"] = {0, 0, 0}; }, "chain.json: link 2: axis: expected a non-zero vector"},
      {[](Json& j) { j["joints"][0]["origin"]["quat"] = {1, 0, 0, 0}; }, "chain.json: joint 1: origin: unknown field 'quat'"},
      {[](Json& j) { j["joints"][0].erase("upper"); }, "chain.json: joint 1: expected both 'lower' and 'upper' or neither"},
      {[](Json& j) { j["joints"][0]["upper"] = -3; }, "chain.json: link 1 (upper): limits: expected lower < upper, got -2 and -3"},
      {[](Json& j) { j["joints"][0]["velocity"] = 0; }, "chain.json: link 1 (upper): velocity: expected a finite limit > 0, got 0"},
      {[](Json& j) { j["joints"][0]["name"] = 3; }, "chain.json: joint 1: name: expected a string, got 3"},
      {[](Json& j) { j["joints"][1]["damping"] = 1; }, "chain.json: joint 2: unknown field 'damping'"},
      {[](Json& j) { j["links"] = Json::array(); }, "chain.json: expected either 'links' (DH) or 'joints', got both"},
      {[](Json& j) { j["joints"] = Json::array(); }, "chain.json: joints: expected a non-empty array of joint objects"},
      {[](Json& j) { j["joints"][1]["parameters"] = Json::array({1, 0, 0, 0, 1, 0, 0, 1, 0, 1}); },
       "chain.json: joint 2: expected either 'parameters' or mass, com and inertia, got 'mass' too"},
      {[](Json& j) {
         for (const char* f : {"mass", "com", "inertia"}) j["joints"][1].erase(f);
         j["joints"][1]["parameters"] = Json::array({1, 0, 0});
       },
       "chain.json: joint 2: parameters: expected an array of 10 numbers, got [1,0,0]"},
  };
  for (const auto& [mutate, message] : cases) {
    Json j = valid_chain();
    mutate(j);
    std::string got = "(no error)";
    try {
      dynkern::parse_robot_json(j.dump(), "chain.json");
    } catch (const dynkern::DataError& e) {
      got = e.what();
    }
    EXPECT_EQ(got.substr(0, std::strlen(message)), message) << got;
  }
  // A DH file has no base link.
  Json dh = valid_robot();
  dh["base"] = "world";
  EXPECT_EQ(error_of(dh).substr(0, 22), "robot.json: base: only");
}

TEST(RobotJson, TorqueScaleWithoutFrictionFlagIsUnknown) {
  Json j = valid_robot();
  j["torque_scale"] = {2.0, 3.0};
  const RobotModel robot = dynkern::parse_robot_json(j.dump());
  EXPECT_EQ(robot.torque_scale(), (std::vector<double>{2.0, 3.0}));
  EXPECT_FALSE(robot.torque_scale_friction().has_value());
}

TEST(RobotJson, SaveAndLoadFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "dynkern_robot_json_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "robot.json").string();
  const RobotModel robot = dynkern::random_robot(3, 2);
  dynkern::save_robot_json(path, robot);
  EXPECT_EQ(dynkern::robot_to_json(dynkern::load_robot_json(path)), dynkern::robot_to_json(robot));
  EXPECT_THROW(dynkern::load_robot_json((dir / "missing.json").string()), dynkern::IoError);
  // Writing into a directory that does not exist fails and leaves nothing.
  const auto bad = dir / "no_such_dir" / "robot.json";
  EXPECT_THROW(dynkern::save_robot_json(bad.string(), robot), dynkern::IoError);
  EXPECT_FALSE(std::filesystem::exists(bad));
  // A bad file names itself in the message.
  {
    std::ofstream out(dir / "bad.json");
    out << "{\"links\": []}";
  }
  try {
    dynkern::load_robot_json((dir / "bad.json").string());
    FAIL();
  } catch (const dynkern::DataError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "bad.json").string() + ": links: expected a non-empty array of link objects, got []");
  }
  std::filesystem::remove_all(dir);
}

struct BadCase {
  const char* name;
  void (*mutate)(Json&);
  const char* message;  // expected prefix
};

const BadCase kBadCases[] = {
    {"negative mass", [](Json& j) { j["links"][1]["mass"] = -1.0; },
     "robot.json: link 2: mass: expected a finite value > 0, got -1"},
    {"zero mass", [](Json& j) { j["links"][0]["mass"] = 0.0; },
     "robot.json: link 1: mass: expected a finite value > 0, got 0"},
    {"asymmetric inertia", [](Json& j) { j["links"][0]["inertia"][0][1] = 0.005; },
     "robot.json: link 1: inertia: expected a symmetric matrix, got I(1,2) = 0.005 but I(2,1) = 0.001"},
    {"indefinite inertia", [](Json& j) { j["links"][1]["inertia"] = {{0.01, 0, 0}, {0, -0.01, 0}, {0, 0, 0.01}}; },
     "robot.json: link 2: inertia: expected a positive definite matrix, got principal moments (-0.01, 0.01, 0.01)"},
    {"triangle inequality", [](Json& j) { j["links"][1]["inertia"] = {{0.01, 0, 0}, {0, 0.01, 0}, {0, 0, 0.03}}; },
     "robot.json: link 2: inertia: expected principal moments satisfying the triangle inequality"},
    {"negative viscous", [](Json& j) { j["links"][0]["viscous"] = -0.1; },
     "robot.json: link 1: viscous: expected a finite value >= 0, got -0.1"},
    {"negative coulomb", [](Json& j) { j["links"][1]["coulomb"] = -2.0; },
     "robot.json: link 2: coulomb: expected a finite value >= 0, got -2"},
    {"missing mass", [](Json& j) { j["links"][0].erase("mass"); }, "robot.json: link 1: missing field 'mass'"},
    {"missing inertia", [](Json& j) { j["links"][1].erase("inertia"); }, "robot.json: link 2: missing field 'inertia'"},
    {"unknown field", [](Json& j) { j["links"][1]["mas"] = 1.0; }, "robot.json: link 2: unknown field 'mas'"},
    {"unknown top-level field", [](Json& j) { j["gravty"] = {0, 0, -9.81}; }, "robot.json: unknown field 'gravty'"},
    {"short com", [](Json& j) { j["links"][0]["com"] = {0.1, 0.2}; },
     "robot.json: link 1: com: expected an array of 3 numbers, got [0.1,0.2]"},
    {"string mass", [](Json& j) { j["links"][0]["mass"] = "2kg"; },
     "robot.json: link 1: mass: expected a number, got \"2kg\""},
    {"inertia not 3x3", [](Json& j) { j["links"][0]["inertia"] = {{1, 0}, {0, 1}}; },
     "robot.json: link 1: inertia: expected a 3 x 3 array of numbers"},
    {"inertia entry not a number", [](Json& j) { j["links"][0]["inertia"][2][2] = nullptr; },
     "robot.json: link 1: inertia: expected a number, got null"},
    {"no links", [](Json& j) { j.erase("links"); }, "robot.json: missing field 'links'"},
    {"link not an object", [](Json& j) { j["links"][1] = 3; }, "robot.json: link 2: expected an object, got 3"},
    {"bad gravity", [](Json& j) { j["gravity"] = {0, -9.81}; },
     "robot.json: gravity: expected an array of 3 numbers, got [0,-9.81]"},
    {"short torque scale", [](Json& j) { j["torque_scale"] = {1.0}; },
     "robot.json: torque_scale: expected an array of 2 numbers (one per link), got [1.0]"},
    {"non-positive torque scale", [](Json& j) { j["torque_scale"] = {1.0, 0.0}; },
     "robot.json: torque_scale[2]: expected a finite value > 0, got 0"},
    {"friction flag without scale", [](Json& j) { j["torque_scale_friction"] = true; },
     "robot.json: torque_scale_friction: given without 'torque_scale'"},
    {"friction flag not a boolean", [](Json& j) { j["torque_scale"] = {1.0, 1.0}; j["torque_scale_friction"] = 1; },
     "robot.json: torque_scale_friction: expected true or false, got 1"},
};

TEST(RobotJson, RejectsBadFilesNamingLinkAndField) {
  for (const BadCase& c : kBadCases) {
    Json j = valid_robot();
    c.mutate(j);
    const std::string message = error_of(j);
    EXPECT_EQ(message.substr(0, std::strlen(c.message)), c.message) << c.name << ": " << message;
  }
}

TEST(RobotJson, RejectsMalformedAndNonFiniteText) {
  auto error = [](const std::string& text) {
    try {
      dynkern::parse_robot_json(text, "r.json");
    } catch (const dynkern::DataError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error("{\"links\": [").substr(0, 22), "r.json: not valid JSON");
  EXPECT_EQ(error("").substr(0, 22), "r.json: not valid JSON");
  EXPECT_EQ(error("[1, 2]"), "r.json: expected a JSON object with a 'links' array, got [1,2]");
  // 1e999 overflows a double: rejected by the parser.
  std::string text = valid_robot().dump();
  text.replace(text.find("\"a\":0.3"), 7, "\"a\":1e999");
  EXPECT_EQ(error(text), "r.json: not valid JSON: number overflow parsing '1e999'");
  // Deep nesting is refused before parsing (it crashed the reader: issue 18).
  EXPECT_EQ(error(std::string(60000, '[') + std::string(60000, ']')), "r.json: nested deeper than 64 levels (not a robot file)");
  EXPECT_EQ(error("{\"links\": [" + std::string(65, '[') + std::string(65, ']') + "]}"),
            "r.json: nested deeper than 64 levels (not a robot file)");
  // Underflow is refused as in CSV files and options (nlohmann alone reads 0).
  text = valid_robot().dump();
  text.replace(text.find("\"a\":0.3"), 7, "\"a\":1e-400");
  EXPECT_EQ(error(text), "r.json: '1e-400' underflows (smaller in magnitude than 4.9e-324; write 0)");
  // Brackets inside strings do not count.
  EXPECT_EQ(error("{\"links\": [], \"x\": \"" + std::string(100, '[') + "\"}").substr(0, 28), "r.json: unknown field 'x' (e");
}

TEST(RobotJson, AtMost1000Links) {
  Json j = valid_robot();
  const Json link = j["links"][0];
  j["links"] = Json::array();
  for (int i = 0; i < 1000; ++i) j["links"].push_back(link);
  EXPECT_EQ(dynkern::parse_robot_json(j.dump(), "r.json").dof(), 1000);
  j["links"].push_back(link);
  EXPECT_EQ(error_of(j), "robot.json: links: at most 1000 links are supported, got 1001");
}

}  // namespace

namespace {

std::string model_error(std::vector<dynkern::LinkParameters> links, Eigen::Vector3d g = RobotModel::standard_gravity()) {
  try {
    RobotModel robot(std::move(links), g);
  } catch (const dynkern::InvalidArgument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RobotModel, ConstructorValidatesEveryLink) {
  EXPECT_EQ(model_error({}), "links: expected at least one link, got none");
  std::vector<dynkern::LinkParameters> links(3);
  links[2].alpha = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(model_error(links), "link 3: alpha: expected a finite value, got NaN");
  links[2].alpha = 0.0;
  links[1].com.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(model_error(links), "link 2: com: expected finite coordinates, got (0, Inf, 0)");
  links[1].com.y() = 0.0;
  links[0].inertia(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(model_error(links), "link 1: inertia: expected finite entries, got NaN at row 2, column 2");
  links[0].inertia(1, 1) = 0.01;
  EXPECT_EQ(model_error(links, Eigen::Vector3d(0, std::nan(""), 0)),
            "gravity: expected finite components, got (0, NaN, 0)");
  EXPECT_EQ(model_error(links), "(no error)");
  // A flat plate (I_3 = I_1 + I_2) is a real body: the triangle inequality holds with equality.
  links[0].inertia = Eigen::Vector3d(0.01, 0.02, 0.03).asDiagonal();
  EXPECT_EQ(model_error(links), "(no error)");
}

TEST(RobotModel, TorqueScaleIsValidated) {
  RobotModel robot = dynkern::random_robot(2, 1);
  EXPECT_THROW(robot.set_torque_scale({1.0}, false), std::invalid_argument);
  EXPECT_THROW(robot.set_torque_scale({1.0, -1.0}, false), std::invalid_argument);
  EXPECT_THROW(robot.set_torque_scale({1.0, std::nan("")}, false), std::invalid_argument);
  robot.set_torque_scale({1.0, 2.0}, false);
  EXPECT_EQ(robot.torque_scale_friction(), std::optional<bool>(false));
  robot.set_torque_scale({}, true);
  EXPECT_FALSE(robot.has_torque_scale());
  EXPECT_FALSE(robot.torque_scale_friction().has_value());
}

}  // namespace
