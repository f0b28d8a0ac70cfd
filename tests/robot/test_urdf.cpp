// URDF robots: torques against orocos-kdl built from the same file by
// kdl_parser (random chains with prismatic joints, fixed links and rotated
// inertial frames; chain selection; fixed branches off the chain), a DH
// robot against its URDF, the writer's round trip, limits and dynamics, and
// one error per kind of bad input.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot_file.hpp"
#include "dynkern/robot/robot_json.hpp"
#include "dynkern/robot/robot_urdf.hpp"
#include "robot/random_chain.hpp"

namespace {

using dynkern::test::random_vector;
constexpr auto tau_of = dynkern::test::rnea_of;
using dynkern::ChainSelection;
using dynkern::RobotModel;
using Eigen::VectorXd;

// KDL's inverse dynamics of the chain base → tip of a URDF text.
class KdlReference {
 public:
  KdlReference(const std::string& urdf, const std::string& base, const std::string& tip) {
    KDL::Tree tree;
    EXPECT_TRUE(kdl_parser::treeFromString(urdf, tree));
    EXPECT_TRUE(tree.getChain(base, tip, chain_));
    solver_ = std::make_unique<KDL::ChainIdSolver_RNE>(chain_, KDL::Vector(0.0, 0.0, -9.81));
  }
  int dof() const { return static_cast<int>(chain_.getNrOfJoints()); }
  VectorXd torques(const VectorXd& q, const VectorXd& qd, const VectorXd& qdd) {
    const int n = dof();
    KDL::JntArray kq(n), kqd(n), kqdd(n), ktau(n);
    for (int i = 0; i < n; ++i) {
      kq(i) = q(i);
      kqd(i) = qd(i);
      kqdd(i) = qdd(i);
    }
    const KDL::Wrenches f_ext(chain_.getNrOfSegments(), KDL::Wrench::Zero());
    EXPECT_GE(solver_->CartToJnt(kq, kqd, kqdd, f_ext, ktau), 0);
    return ktau.data;
  }

 private:
  KDL::Chain chain_;
  std::unique_ptr<KDL::ChainIdSolver_RNE> solver_;
};

// Largest |ours − KDL| relative to the largest |τ| over random states.
double worst_error(const RobotModel& robot, KdlReference& kdl, std::uint64_t seed, int states = 30) {
  EXPECT_EQ(robot.dof(), kdl.dof());
  dynkern::Rng rng(seed);
  double worst = 0.0;
  for (int t = 0; t < states; ++t) {
    const int n = robot.dof();
    const VectorXd q = random_vector(rng, n, 1.5), qd = random_vector(rng, n, 2), qdd = random_vector(rng, n, 4);
    const VectorXd ours = tau_of(robot, q, qd, qdd), theirs = kdl.torques(q, qd, qdd);
    worst = std::max(worst, (ours - theirs).lpNorm<Eigen::Infinity>() / theirs.lpNorm<Eigen::Infinity>());
  }
  return worst;
}

std::string error_of(const std::string& text, const ChainSelection& selection = {}) {
  try {
    dynkern::parse_robot_urdf(text, "arm.urdf", selection);
  } catch (const dynkern::DataError& e) {
    return e.what();
  }
  return "(no error)";
}

class UrdfDof : public ::testing::TestWithParam<int> {};

TEST_P(UrdfDof, MatchesKdlFromTheSameFile) {
  const int n = GetParam();
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    const bool tool = seed != 1;
    const dynkern::test::UrdfChain c = dynkern::test::random_urdf_chain(n, 100 * n + seed, true, tool);
    const RobotModel robot = dynkern::parse_robot_urdf(c.text, "random.urdf");
    ASSERT_EQ(robot.dof(), n);
    EXPECT_EQ(robot.joint(n - 1).link, c.tip);  // the default tip; the tool merged into it
    EXPECT_EQ(robot.base_link(), "base");
    KdlReference kdl(c.text, c.base, tool ? c.tool : c.tip);
    EXPECT_LE(worst_error(robot, kdl, seed), 1e-9) << "dof " << n << " seed " << seed;
  }
}

TEST_P(UrdfDof, DhRobotAndItsUrdfGiveTheSameTorques) {
  const int n = GetParam();
  const RobotModel dh = dynkern::random_robot(n, 40 + static_cast<unsigned>(n));
  const std::string urdf = dynkern::robot_to_urdf(dh);
  const RobotModel read = dynkern::parse_robot_urdf(urdf, "dh.urdf");
  ASSERT_FALSE(read.is_dh());
  dynkern::Rng rng(41, static_cast<std::uint64_t>(n));
  for (int t = 0; t < 20; ++t) {
    const VectorXd q = random_vector(rng, n, M_PI), qd = random_vector(rng, n, 2), qdd = random_vector(rng, n, 4);
    const VectorXd a = tau_of(dh, q, qd, qdd), b = tau_of(read, q, qd, qdd);
    EXPECT_LE((a - b).lpNorm<Eigen::Infinity>(), 1e-12 * a.lpNorm<Eigen::Infinity>());
  }
  KdlReference kdl(urdf, "base", "link" + std::to_string(n));
  EXPECT_LE(worst_error(dh, kdl, 42), 1e-9);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(read.joint(i).type, dynkern::JointType::Continuous);  // DH joints have no limits
    EXPECT_EQ(read.joint(i).viscous, dh.joint(i).viscous);
    EXPECT_EQ(read.joint(i).coulomb, dh.joint(i).coulomb);
  }
}

INSTANTIATE_TEST_SUITE_P(Dof, UrdfDof, ::testing::Range(1, 8));

TEST(Urdf, TipAndBaseSelectSubChainsLikeKdl) {
  const dynkern::test::UrdfChain c = dynkern::test::random_urdf_chain(5, 7, true, true);
  ChainSelection to_l3;
  to_l3.tip_link = "l3";
  const RobotModel first = dynkern::parse_robot_urdf(c.text, "random.urdf", to_l3);
  ASSERT_EQ(first.dof(), 3);
  KdlReference kdl_first(c.text, "base", "l3");
  EXPECT_LE(worst_error(first, kdl_first, 1), 1e-9);

  ChainSelection from_l2;
  from_l2.base_link = "l2";
  const RobotModel last = dynkern::parse_robot_urdf(c.text, "random.urdf", from_l2);
  ASSERT_EQ(last.dof(), 3);
  EXPECT_EQ(last.base_link(), "l2");
  KdlReference kdl_last(c.text, "l2", "tool");
  EXPECT_LE(worst_error(last, kdl_last, 2), 1e-9);
}

// xyz and rpy of a transform, as URDF text.
std::string origin_text(const Eigen::Matrix3d& r, const Eigen::Vector3d& p) {
  const Eigen::Vector3d ypr = r.eulerAngles(2, 1, 0);
  return "xyz=\"" + dynkern::test::urdf_triple(p) + "\" rpy=\"" +
         dynkern::test::urdf_triple(Eigen::Vector3d(ypr(2), ypr(1), ypr(0))) + "\"";
}

std::string link_text(const std::string& name, double mass, const Eigen::Vector3d& com, double ixx, double iyy,
                      double izz) {
  return "<link name=\"" + name + "\"><inertial><origin xyz=\"" + dynkern::test::urdf_triple(com) +
         "\"/><mass value=\"" + dynkern::test::urdf_number(mass) + "\"/><inertia ixx=\"" +
         dynkern::test::urdf_number(ixx) + "\" ixy=\"0.001\" ixz=\"0\" iyy=\"" + dynkern::test::urdf_number(iyy) +
         "\" iyz=\"0.002\" izz=\"" + dynkern::test::urdf_number(izz) + "\"/></inertial></link>\n";
}

std::string joint_text(const std::string& name, const char* type, const std::string& parent, const std::string& child,
                       const std::string& origin, const char* axis = "0 0 1") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><origin " + origin + "/><axis xyz=\"" + axis + "\"/>" +
         (std::string(type) == "revolute" ? "<limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"1\"/>" : "") +
         "</joint>\n";
}

TEST(Urdf, FixedBranchesOffTheChainAreMergedIntoTheirLink) {
  // A: link l1 carries two fixed leaves f1 and f2, and a movable side branch;
  // B: the same bodies with f1 and f2 put on the path l1 → f1 → f2 → l2 (the
  // world poses unchanged), which KDL's chain includes.
  const Eigen::Matrix3d ra = dynkern::test::rpy_matrix({0.0, 0.0, 0.3}), rb = dynkern::test::rpy_matrix({0.4, -0.2, 0.1});
  const Eigen::Vector3d pa(0.1, 0.0, 0.05), pb(0.0, 0.2, -0.1), p2(0.0, 0.0, 0.3);
  const std::string bodies = "<link name=\"base\"/>\n" + link_text("l1", 2.0, {0.05, 0.0, 0.1}, 0.03, 0.04, 0.02) +
                             link_text("f1", 0.7, {0.01, 0.02, 0.0}, 0.004, 0.005, 0.003) +
                             link_text("f2", 1.1, {0.0, -0.03, 0.02}, 0.006, 0.007, 0.005) +
                             link_text("l2", 1.5, {0.1, 0.0, 0.0}, 0.02, 0.03, 0.025) +
                             link_text("side", 0.9, {0.05, 0.0, 0.0}, 0.01, 0.01, 0.01);
  const std::string j1 = joint_text("j1", "revolute", "base", "l1", origin_text(Eigen::Matrix3d::Identity(), {0, 0, 0.2}), "0 1 0");
  const std::string side = joint_text("js", "revolute", "l1", "side", origin_text(Eigen::Matrix3d::Identity(), {0.2, 0, 0}));
  const std::string a = "<robot name=\"a\">\n" + bodies + j1 + side + joint_text("fa", "fixed", "l1", "f1", origin_text(ra, pa)) +
                        joint_text("fb", "fixed", "l1", "f2", origin_text(rb, pb)) +
                        joint_text("j2", "continuous", "l1", "l2", origin_text(Eigen::Matrix3d::Identity(), p2), "1 0 0") +
                        "</robot>\n";
  const std::string b = "<robot name=\"b\">\n" + bodies + j1 + side + joint_text("fa", "fixed", "l1", "f1", origin_text(ra, pa)) +
                        joint_text("fb", "fixed", "f1", "f2", origin_text(ra.transpose() * rb, ra.transpose() * (pb - pa))) +
                        joint_text("j2", "continuous", "f2", "l2", origin_text(rb.transpose(), rb.transpose() * (p2 - pb)), "1 0 0") +
                        "</robot>\n";
  EXPECT_NE(error_of(a).find("several chains"), std::string::npos) << error_of(a);
  EXPECT_NE(error_of(a).find("candidate tips: l2, side"), std::string::npos) << error_of(a);
  ChainSelection to_l2;
  to_l2.tip_link = "l2";
  const RobotModel merged = dynkern::parse_robot_urdf(a, "a.urdf", to_l2);
  ASSERT_EQ(merged.dof(), 2);
  EXPECT_DOUBLE_EQ(merged.joint(0).inertial.mass, 2.0 + 0.7 + 1.1);
  KdlReference kdl(b, "base", "l2");
  EXPECT_LE(worst_error(merged, kdl, 3), 1e-9);
  EXPECT_LE(worst_error(dynkern::parse_robot_urdf(b, "b.urdf", to_l2), kdl, 4), 1e-9);
}

TEST(Urdf, ReadsTypesNamesLimitsAndDynamics) {
  const std::string text = R"(<robot name="r">
    <link name="world"/>
    <joint name="shoulder" type="revolute"><parent link="world"/><child link="upper"/>
      <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 2"/>
      <limit lower="-2.5" upper="1.5" effort="80" velocity="2.2"/><dynamics damping="0.4" friction="1.2"/></joint>
    <link name="upper"><inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05"/></inertial></link>
    <joint name="wrist" type="continuous"><parent link="upper"/><child link="hand"/>
      <axis xyz="1 0 0"/><limit effort="5" velocity="3"/></joint>
    <link name="hand"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
    <joint name="slide" type="prismatic"><parent link="hand"/><child link="finger"/>
      <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/><dynamics damping="3"/></joint>
    <link name="finger"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  </robot>)";
  const RobotModel r = dynkern::parse_robot_urdf(text, "r.urdf");
  ASSERT_EQ(r.dof(), 3);
  EXPECT_EQ(r.base_link(), "world");
  const dynkern::Joint &s = r.joint(0), &w = r.joint(1), &p = r.joint(2);
  EXPECT_EQ(s.name, "shoulder");
  EXPECT_EQ(s.link, "upper");
  EXPECT_EQ(s.type, dynkern::JointType::Revolute);
  EXPECT_EQ(s.axis, Eigen::Vector3d(0, 0, 1));  // normalised
  EXPECT_EQ(s.origin.translation(), Eigen::Vector3d(0, 0, 0.3));
  EXPECT_EQ(s.limits.lower, -2.5);
  EXPECT_EQ(s.limits.upper, 1.5);
  EXPECT_EQ(s.limits.effort, 80.0);
  EXPECT_EQ(s.limits.velocity, 2.2);
  EXPECT_EQ(s.viscous, 0.4);
  EXPECT_EQ(s.coulomb, 1.2);
  EXPECT_EQ(w.type, dynkern::JointType::Continuous);
  EXPECT_FALSE(w.limits.has_position());
  EXPECT_EQ(w.limits.velocity, 3.0);
  EXPECT_EQ(w.viscous, 0.0);
  EXPECT_EQ(p.type, dynkern::JointType::Prismatic);
  EXPECT_EQ(p.limits.upper, 0.04);
  EXPECT_EQ(p.viscous, 3.0);
  EXPECT_EQ(p.inertial.mass, 0.1);
  EXPECT_NO_THROW(r.check_physical());
}

TEST(Urdf, WriterRoundTripsAGeneralChain) {
  RobotModel robot = dynkern::test::random_chain(6, 55);
  const RobotModel read = dynkern::parse_robot_urdf(dynkern::robot_to_urdf(robot), "w.urdf");
  ASSERT_EQ(read.dof(), 6);
  for (int i = 0; i < 6; ++i) {
    const dynkern::Joint &a = robot.joint(i), &b = read.joint(i);
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.link, a.link);
    EXPECT_EQ(b.type, a.type == dynkern::JointType::Revolute ? dynkern::JointType::Continuous : a.type);
    EXPECT_EQ(b.limits.lower, a.limits.lower);
    EXPECT_EQ(b.limits.upper, a.limits.upper);
    EXPECT_EQ(b.viscous, a.viscous);
    EXPECT_EQ(b.coulomb, a.coulomb);
    EXPECT_EQ(b.inertial.mass, a.inertial.mass);
    EXPECT_EQ(b.inertial.com, a.inertial.com);
    EXPECT_EQ(b.inertial.inertia, a.inertial.inertia);
    EXPECT_EQ(b.origin.translation(), a.origin.translation());
    EXPECT_LE((b.origin.rotation() - a.origin.rotation()).lpNorm<Eigen::Infinity>(), 1e-15);
    EXPECT_LE((b.axis - a.axis).lpNorm<Eigen::Infinity>(), 1e-15);
  }
  RobotModel tilted(robot.joints(), Eigen::Vector3d(0, -9.81, 0));
  EXPECT_THROW(dynkern::robot_to_urdf(tilted), std::invalid_argument);
}

TEST(Urdf, MassPropertiesAreCheckedWhenSimulatingNotWhenLoading) {
  const std::string text = R"(<robot name="r"><link name="b"/>
    <joint name="j1" type="continuous"><parent link="b"/><child link="l1"/><axis xyz="0 0 1"/></joint>
    <link name="l1"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
    <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/></joint>
    <link name="l2"/></robot>)";
  const RobotModel r = dynkern::parse_robot_urdf(text, "r.urdf");
  try {
    r.check_physical();
    FAIL() << "no exception";
  } catch (const dynkern::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "link 2 (l2): mass: expected a finite value > 0, got 0");
  }
  std::string indefinite = text;
  indefinite.replace(indefinite.find("<link name=\"l2\"/>"), 17,
                     "<link name=\"l2\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0.2\" ixz=\"0\" iyy=\"0.1\" "
                     "iyz=\"0\" izz=\"0.1\"/></inertial></link>");
  try {
    dynkern::parse_robot_urdf(indefinite, "r.urdf").check_physical();
    FAIL() << "no exception";
  } catch (const dynkern::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("link 2 (l2): inertia: expected a positive definite matrix"), std::string::npos)
        << e.what();
  }
}

TEST(Urdf, BadInputNamesTheFileAndTheElement) {
  const std::string head = "<robot name=\"r\"><link name=\"b\"/><link name=\"l1\"/><link name=\"l2\"/>";
  auto joint = [](const char* name, const char* type, const char* parent, const char* child, const char* extra = "") {
    return std::string("<joint name=\"") + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
           "\"/><child link=\"" + child + "\"/>" + extra + "</joint>";
  };
  const std::string chain = head + joint("j1", "continuous", "b", "l1") + joint("j2", "continuous", "l1", "l2");
  EXPECT_EQ(error_of(chain + "</robot>"), "(no error)");
  const std::string malformed = error_of("<robot name=\"r\">\n<link name=\"b\">\n</robot>");
  EXPECT_TRUE(malformed.starts_with("arm.urdf: not valid XML: line ")) << malformed;
  EXPECT_TRUE(error_of("<robat/>").starts_with("arm.urdf: not a valid URDF: ")) << error_of("<robat/>");
  EXPECT_EQ(error_of(head + joint("j1", "continuous", "b", "l1") + joint("j2", "continuous", "b", "l2") +
                     joint("j3", "continuous", "l1", "l2") + "</robot>"),
            "arm.urdf: closed loop: link 'l2' is the child of joints 'j2' and 'j3' (only trees are supported)");
  EXPECT_EQ(error_of(head + joint("j1", "floating", "b", "l1") + joint("j2", "continuous", "l1", "l2") + "</robot>"),
            "arm.urdf: joint 'j1': type 'floating' is not supported (only revolute, continuous, prismatic and fixed joints)");
  EXPECT_NE(error_of(head + joint("j1", "planar", "b", "l1", "<axis xyz=\"0 0 1\"/>") + joint("j2", "continuous", "l1", "l2") +
                     "</robot>")
                .find("joint 'j1': type 'planar' is not supported"),
            std::string::npos);
  EXPECT_EQ(error_of(chain + joint("j3", "continuous", "l2", "l3", "<mimic joint=\"j1\"/>") + "<link name=\"l3\"/></robot>"),
            "arm.urdf: joint 'j3': mimic joints are not supported");
  EXPECT_EQ(error_of(head + joint("j1", "fixed", "b", "l1") + joint("j2", "fixed", "l1", "l2") + "</robot>"),
            "arm.urdf: chain 'b' -> 'b' has no movable joints (revolute, continuous or prismatic)");
  ChainSelection bad_tip;
  bad_tip.tip_link = "hand";
  EXPECT_EQ(error_of(chain + "</robot>", bad_tip), "arm.urdf: tip link 'hand' not found (links: b, l1, l2)");
  ChainSelection bad_base;
  bad_base.base_link = "l2";
  bad_base.tip_link = "l1";
  EXPECT_EQ(error_of(chain + "</robot>", bad_base), "arm.urdf: tip link 'l1' is not below base link 'l2'");
  EXPECT_NE(error_of(head + joint("j1", "continuous", "b", "l1", "<axis xyz=\"0 0 0\"/>") + joint("j2", "continuous", "l1", "l2") +
                     "</robot>")
                .find("arm.urdf: link 1 (l1): axis: expected a non-zero vector"),
            std::string::npos);
}

class RobotFileTest : public ::testing::Test {
 protected:
  std::filesystem::path dir_ = std::filesystem::temp_directory_path() / "dynkern_test_robot_file";
  void SetUp() override { std::filesystem::create_directories(dir_); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
};

TEST_F(RobotFileTest, LoadRobotDetectsTheFormatByContent) {
  const RobotModel dh = dynkern::random_robot(3, 5);
  const std::string urdf_named_json = write("really_urdf.json", "\n  " + dynkern::robot_to_urdf(dh));
  const std::string json_named_urdf = write("really_json.urdf", dynkern::robot_to_json(dh));
  EXPECT_FALSE(dynkern::load_robot(urdf_named_json).is_dh());
  EXPECT_TRUE(dynkern::load_robot(json_named_urdf).is_dh());
  ChainSelection tip;
  tip.tip_link = "link2";
  EXPECT_EQ(dynkern::load_robot(urdf_named_json, tip).dof(), 2);
  EXPECT_THROW(dynkern::load_robot(json_named_urdf, tip), dynkern::DataError);
  EXPECT_THROW(dynkern::load_robot(write("text.txt", "robot: 3 links")), dynkern::DataError);
  EXPECT_THROW(dynkern::load_robot(write("empty.urdf", "")), dynkern::DataError);
  EXPECT_THROW(dynkern::load_robot((dir_ / "missing.urdf").string()), dynkern::IoError);
  // save_robot picks the format by extension.
  const std::string out = (dir_ / "out.URDF").string();
  dynkern::save_robot(out, dh);
  EXPECT_EQ(dynkern::detect_robot_format(dynkern::robot_to_urdf(dh), out), dynkern::RobotFormat::Urdf);
  EXPECT_FALSE(dynkern::load_robot(out).is_dh());
}

// The arm files of robots/: they load, are physically consistent, and their
// forward kinematics at q = 0 (KDL from the same file, through the fixed
// flange frames) is the data sheets' zero pose.
struct ArmCase {
  const char* file;
  int dof;
  const char* tip;          // the flange frame
  Eigen::Vector3d flange;   // its position at q = 0 (m)
};

TEST(Arms, LoadAndHaveTheirDataSheetZeroPose) {
  const ArmCase arms[] = {
      // UR5: (a2 + a3, -(d4 + d6), d1 - d5) of UR's DH table.
      {"ur5.urdf", 6, "wrist_3_link_dh_frame", {-0.425 - 0.39225, -(0.10915 + 0.0823), 0.089159 - 0.09465}},
      // Panda: Franka's documented flange at (0.088, 0, 0.926) m for q = 0.
      {"panda.urdf", 7, "panda_link8", {0.088, 0.0, 0.333 + 0.316 + 0.384 - 0.107}},
      // WAM: straight up, d3 + d5 + d7 = 0.91 m (a3 and a4 cancel).
      {"wam7.urdf", 7, "wam_link7_dh_frame", {0.0, 0.0, 0.55 + 0.3 + 0.06}},
  };
  for (const ArmCase& arm : arms) {
    const std::string path = std::string(DYNKERN_SOURCE_DIR) + "/robots/" + arm.file;
    const RobotModel robot = dynkern::load_robot(path);
    ASSERT_EQ(robot.dof(), arm.dof) << arm.file;
    EXPECT_NO_THROW(robot.check_physical()) << arm.file;
    for (int i = 0; i < arm.dof; ++i) EXPECT_TRUE(robot.joint(i).limits.has_position()) << arm.file << " joint " << i + 1;
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    KDL::Tree tree;
    ASSERT_TRUE(kdl_parser::treeFromString(text, tree));
    KDL::Chain chain;
    ASSERT_TRUE(tree.getChain(robot.base_link(), arm.tip, chain));
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::Frame flange;
    ASSERT_GE(fk.JntToCart(KDL::JntArray(chain.getNrOfJoints()), flange), 0);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(flange.p(k), arm.flange(k), 1e-12) << arm.file << " axis " << k;
    KdlReference kdl(text, robot.base_link(), arm.tip);
    EXPECT_LE(worst_error(robot, kdl, 9), 1e-9) << arm.file;
  }
  // The IAS mounting of the WAM: gravity along +z of its base.
  const RobotModel ias = dynkern::load_robot(std::string(DYNKERN_SOURCE_DIR) + "/robots/wam7_ias.urdf");
  const RobotModel up = dynkern::load_robot(std::string(DYNKERN_SOURCE_DIR) + "/robots/wam7.urdf");
  const RobotModel flipped(up.joints(), Eigen::Vector3d(0, 0, 9.81));
  dynkern::Rng rng(10);
  for (int t = 0; t < 10; ++t) {
    const VectorXd q = random_vector(rng, 7, 1.5), qd = random_vector(rng, 7, 1), qdd = random_vector(rng, 7, 1);
    const VectorXd a = tau_of(ias, q, qd, qdd), b = tau_of(flipped, q, qd, qdd);
    EXPECT_LE((a - b).lpNorm<Eigen::Infinity>(), 1e-12 * a.lpNorm<Eigen::Infinity>());
  }
}

}  // namespace
