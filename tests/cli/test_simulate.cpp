// `dynkern simulate` end to end: the files it writes, checked against the
// library recomputing the torques, its seed rules, the train/test scale
// rule, thread invariance, and one-line errors that leave no file behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "dynkern/io/csv.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot_file.hpp"
#include "dynkern/robot/robot_json.hpp"
#include "support/cli.hpp"

namespace fs = std::filesystem;

namespace {

class SimulateCli : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return dir_.file(name); }

  // Runs `dynkern simulate <args>` in the test directory; returns the exit
  // status and keeps stderr.
  int run(const std::string& args) {
    const dynkern::testing::CliResult r = dynkern::testing::run_cli(dir_, "simulate " + args);
    stderr_ = r.err;
    return r.code;
  }

  std::string bytes(const std::string& name) const { return dynkern::testing::read_text(path(name)); }

  // Torques of every row recomputed from the robot file: RNEA (+ friction),
  // divided by the file's scale when `normalised`.
  static dynkern::Matrix recompute(const dynkern::RobotModel& robot, const dynkern::Dataset& d, bool friction,
                                   bool normalised) {
    const int n = robot.dof();
    dynkern::RneaWorkspace ws(robot);
    dynkern::Matrix tau(d.size(), n);
    for (dynkern::Index s = 0; s < d.size(); ++s) {
      const Eigen::VectorXd q = d.X.row(s).segment(0, n).transpose(), qd = d.X.row(s).segment(n, n).transpose(),
                            qdd = d.X.row(s).segment(2 * n, n).transpose();
      Eigen::VectorXd t(n);
      dynkern::rnea(robot, ws, q, qd, qdd, t);
      if (friction) dynkern::add_friction_torques(robot, qd, t);
      if (normalised) {
        for (int i = 0; i < n; ++i) t(i) /= robot.torque_scale()[static_cast<std::size_t>(i)];
      }
      tau.row(s) = t.transpose();
    }
    return tau;
  }

  dynkern::testing::TempDir dir_;
  std::string stderr_;
};

TEST_F(SimulateCli, WritesRneaTorquesOfTheRobotItSaves) {
  ASSERT_EQ(run("--dof 3 --robot-seed 4 --seed 10 --samples 300 --friction --normalize --noise 0.05 "
                "--robot-out robot.json --out train.csv --clean-out clean.csv"),
            0)
      << stderr_;
  EXPECT_EQ(stderr_, "");
  const dynkern::RobotModel robot = dynkern::load_robot_json(path("robot.json"));
  ASSERT_EQ(robot.dof(), 3);
  ASSERT_TRUE(robot.has_torque_scale());
  EXPECT_EQ(robot.torque_scale_friction(), std::optional<bool>(true));
  const dynkern::Dataset noisy = dynkern::read_dataset_csv(path("train.csv"), dynkern::TauColumns::Required);
  const dynkern::Dataset clean = dynkern::read_dataset_csv(path("clean.csv"), dynkern::TauColumns::Required);
  ASSERT_EQ(noisy.size(), 300);
  EXPECT_EQ(noisy.X, clean.X);
  const dynkern::Matrix expected = recompute(robot, clean, true, true);
  EXPECT_LE((clean.tau - expected).cwiseAbs().maxCoeff(), 1e-12);
  // Normalised by the largest noise-free |τ| of each joint: peaks at exactly 1.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(clean.tau.col(i).cwiseAbs().maxCoeff(), 1.0);
  const double sd = std::sqrt((noisy.tau - clean.tau).array().square().mean());
  EXPECT_GT(sd, 0.04);
  EXPECT_LT(sd, 0.06);
}

TEST_F(SimulateCli, StatesDependOnlyOnSeedAndRobotOnlyOnRobotSeed) {
  ASSERT_EQ(run("--dof 2 --robot-seed 1 --seed 5 --samples 50 --out a.csv --robot-out ra.json"), 0) << stderr_;
  ASSERT_EQ(run("--dof 2 --robot-seed 2 --seed 5 --samples 50 --out b.csv --robot-out rb.json"), 0) << stderr_;
  ASSERT_EQ(run("--dof 2 --robot-seed 1 --seed 6 --samples 50 --out c.csv --robot-out rc.json"), 0) << stderr_;
  const auto a = dynkern::read_dataset_csv(path("a.csv")), b = dynkern::read_dataset_csv(path("b.csv")),
             c = dynkern::read_dataset_csv(path("c.csv"));
  EXPECT_EQ(a.X, b.X);   // same --seed, other robot: same states
  EXPECT_NE(a.tau, b.tau);
  EXPECT_NE(a.X, c.X);   // other --seed: other states
  EXPECT_EQ(bytes("ra.json"), bytes("rc.json"));  // same robot
  EXPECT_NE(bytes("ra.json"), bytes("rb.json"));
  // Friction and noise change the torques, never the states.
  ASSERT_EQ(run("--dof 2 --robot-seed 1 --seed 5 --samples 50 --friction --noise 0.3 --out d.csv"), 0) << stderr_;
  EXPECT_EQ(dynkern::read_dataset_csv(path("d.csv")).X, a.X);
}

TEST_F(SimulateCli, TestSetOfASavedRobotReusesItsScale) {
  ASSERT_EQ(run("--dof 3 --robot-seed 7 --seed 1 --samples 400 --normalize --robot-out r.json --out train.csv"), 0)
      << stderr_;
  const std::string saved = bytes("r.json");
  ASSERT_EQ(run("--robot r.json --seed 2 --samples 400 --normalize --robot-out r2.json --out test.csv"), 0) << stderr_;
  EXPECT_EQ(bytes("r2.json"), saved);  // scale kept, not recomputed
  const dynkern::RobotModel robot = dynkern::load_robot_json(path("r.json"));
  const dynkern::Dataset test = dynkern::read_dataset_csv(path("test.csv"), dynkern::TauColumns::Required);
  EXPECT_LE((test.tau - recompute(robot, test, false, true)).cwiseAbs().maxCoeff(), 1e-12);
  // The scale was computed without friction: a friction test set is refused.
  EXPECT_EQ(run("--robot r.json --seed 2 --samples 10 --normalize --friction --out bad.csv"), 1);
  EXPECT_EQ(stderr_.rfind("dynkern simulate: error: torque_scale: expected a scale computed with friction", 0), 0u)
      << stderr_;
  EXPECT_FALSE(fs::exists(path("bad.csv")));
  // Without --normalize the file's scale is ignored: raw N·m.
  ASSERT_EQ(run("--robot r.json --seed 2 --samples 400 --out raw.csv"), 0) << stderr_;
  const dynkern::Dataset raw = dynkern::read_dataset_csv(path("raw.csv"), dynkern::TauColumns::Required);
  EXPECT_LE((raw.tau - recompute(robot, raw, false, false)).cwiseAbs().maxCoeff(), 1e-12 * raw.tau.cwiseAbs().maxCoeff());
}

TEST_F(SimulateCli, SameBytesAtOneAndTwoThreads) {
  for (const std::string mode : {"", "--trajectory --trajectory-count 3 "}) {
    const std::string args = "--dof 7 --robot-seed 3 --seed 9 --samples 5001 --friction --normalize --noise 0.05 " + mode;
    ASSERT_EQ(run(args + "--threads 1 --out one.csv --clean-out one_clean.csv --robot-out one.json"), 0) << stderr_;
    ASSERT_EQ(run(args + "--threads 2 --out two.csv --clean-out two_clean.csv --robot-out two.json"), 0) << stderr_;
    EXPECT_EQ(bytes("one.csv"), bytes("two.csv")) << mode;
    EXPECT_EQ(bytes("one_clean.csv"), bytes("two_clean.csv")) << mode;
    EXPECT_EQ(bytes("one.json"), bytes("two.json")) << mode;
  }
}

TEST_F(SimulateCli, TrajectoryModeStaysInItsRanges) {
  ASSERT_EQ(run("--dof 2 --robot-seed 1 --seed 3 --samples 2000 --trajectory --trajectory-harmonics 3 "
                "--trajectory-band 0.2,0.5 --trajectory-rate 50 --q-range=-1,1 --qd-range=-0.5,0.5 "
                "--qdd-range=-1,1 --out t.csv"),
            0)
      << stderr_;
  const dynkern::Dataset t = dynkern::read_dataset_csv(path("t.csv"));
  const double bound[3] = {1.0, 0.5, 1.0};
  for (int c = 0; c < 6; ++c) EXPECT_LE(t.X.col(c).cwiseAbs().maxCoeff(), bound[c / 2] + 1e-12) << "column " << c;
  // Consecutive rows are 20 ms apart on one smooth trajectory.
  EXPECT_LT((t.X.col(0).tail(1999) - t.X.col(0).head(1999)).cwiseAbs().maxCoeff(), 0.5 * 0.02 + 1e-9);
}

TEST_F(SimulateCli, BadInputGivesOneLineErrorAndNoFile) {
  const std::string ok = "--samples 10 --seed 1 ";
  dynkern::testing::write_text(path("bad.json"), R"({"links": [{"a": 0.1, "alpha": 0, "d": 0, "mass": 1,
      "com": [0, 0, 0], "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 3]]}]})");
  const std::pair<std::string, std::string> cases[] = {
      {"--dof 0 --robot-seed 1 " + ok, "--dof: expected an integer in [1, 1000], got 0"},
      {"--dof 2 --robot-seed 1 --samples 0 --seed 1", "--samples: expected an integer >= 1, got 0"},
      {"--dof 2 --robot-seed 1 " + ok + "--q-range 2,1", "--q-range: expected lo < hi, got 2,1"},
      {"--dof 2 --robot-seed 1 " + ok + "--qd-range 1,1", "--qd-range: expected lo < hi, got 1,1"},
      {"--dof 2 --robot-seed 1 " + ok + "--qdd-range abc", "--qdd-range: expected lo,hi"},
      {"--dof 2 --robot-seed 1 " + ok + "--noise -0.1", "--noise: expected a finite standard deviation >= 0, got -0.1"},
      {"--dof 2 --robot bad.json --robot-seed 1 " + ok, "--robot: expected either --robot or --robot-seed"},
      {"--dof 2 " + ok, "--robot-seed: expected --robot-seed R or --robot FILE, got neither"},
      {"--robot-seed 1 " + ok, "--dof: expected the number of joints"},
      {"--robot missing.json " + ok, "--robot: cannot read 'missing.json'"},
      {"--robot bad.json " + ok, "bad.json: link 1: inertia: expected principal moments satisfying the triangle inequality"},
      {"--dof 2 --robot-seed 1 " + ok + "--trajectory-rate 10", "--trajectory-rate: expected --trajectory as well"},
      {"--dof 2 --robot-seed 1 " + ok + "--trajectory --trajectory-band 0,1", "trajectory-band: expected frequencies > 0"},
      {"--dof 2 --robot-seed 1 " + ok + "--clean-out out.csv", "--clean-out 'out.csv' is the same file as --out 'out.csv'"},
      {"--dof 2 --robot-seed 1 " + ok + "--robot-out no_dir/r.json", "--robot-out: cannot write 'no_dir/r.json'"},
  };
  for (const auto& [args, message] : cases) {
    const std::string full = args.find("--out") == std::string::npos ? args + " --out out.csv" : args;
    EXPECT_EQ(run(full), 1) << full;
    EXPECT_EQ(stderr_.rfind("dynkern simulate: error: " + message, 0), 0u) << full << "\n" << stderr_;
    EXPECT_EQ(std::count(stderr_.begin(), stderr_.end(), '\n'), 1) << stderr_;
    EXPECT_FALSE(fs::exists(path("out.csv"))) << full;
  }
  // A malformed value is a command-line error (exit code 2), as for every command's seeds.
  EXPECT_EQ(run("--dof 2 --robot-seed 1 --samples 10 --seed x1 --out out.csv"), 2);
  EXPECT_EQ(stderr_.rfind("dynkern simulate: error: --seed: expected an integer in [0, 2^64), got 'x1'", 0), 0u) << stderr_;
  // Nothing but the input file is left in the directory.
  EXPECT_EQ(dir_.entries(), 1u);
}

TEST_F(SimulateCli, UrdfRobotsInTheirJointRanges) {
  const std::string panda = std::string(DYNKERN_SOURCE_DIR) + "/robots/panda.urdf";
  ASSERT_EQ(run("--robot " + panda + " --seed 4 --samples 300 --friction --normalize --robot-out p.json --out d.csv"), 0)
      << stderr_;
  const dynkern::RobotModel saved = dynkern::load_robot_json(path("p.json"));
  const dynkern::RobotModel urdf = dynkern::load_robot(panda);
  ASSERT_EQ(saved.dof(), 7);
  EXPECT_EQ(saved.parameters(), urdf.parameters());
  const dynkern::Dataset d = dynkern::read_dataset_csv(path("d.csv"));
  const dynkern::Matrix expected = recompute(saved, d, true, true);
  EXPECT_LE((d.tau - expected).cwiseAbs().maxCoeff(), 1e-12);
  for (int i = 0; i < 7; ++i) {  // positions within the joint limits, velocities within ±min(2, limit)
    const dynkern::JointLimits& l = urdf.joint(i).limits;
    EXPECT_GE(d.X.col(i).minCoeff(), *l.lower);
    EXPECT_LE(d.X.col(i).maxCoeff(), *l.upper);
    EXPECT_LE(d.X.col(7 + i).cwiseAbs().maxCoeff(), std::min(2.0, *l.velocity));
  }
  // A sub-chain, written back as URDF, gives the same torques.
  ASSERT_EQ(run("--robot " + panda + " --tip-link panda_link4 --seed 5 --samples 50 --robot-out p4.urdf --out d4.csv"), 0)
      << stderr_;
  const dynkern::Dataset d4 = dynkern::read_dataset_csv(path("d4.csv"));
  EXPECT_EQ(d4.dof, 4);
  const dynkern::Matrix again = recompute(dynkern::load_robot(path("p4.urdf")), d4, false, false);
  EXPECT_LE((d4.tau - again).cwiseAbs().maxCoeff(), 1e-12 * d4.tau.cwiseAbs().maxCoeff());
}

TEST_F(SimulateCli, BadUrdfInputGivesOneLineErrorAndNoFile) {
  const std::string panda = std::string(DYNKERN_SOURCE_DIR) + "/robots/panda.urdf";
  dynkern::testing::write_text(path("light.urdf"), R"(<robot name="r"><link name="b"/>
    <joint name="j1" type="continuous"><parent link="b"/><child link="l1"/><axis xyz="0 0 1"/></joint>
    <link name="l1"/></robot>)");
  dynkern::testing::write_text(path("fork.urdf"), R"(<robot name="r"><link name="b"/><link name="l1"/><link name="l2"/>
    <joint name="j1" type="continuous"><parent link="b"/><child link="l1"/></joint>
    <joint name="j2" type="continuous"><parent link="b"/><child link="l2"/></joint></robot>)");
  const std::string ok = "--samples 10 --seed 1 ";
  const std::pair<std::string, std::string> cases[] = {
      {"--dof 2 --robot-seed 1 --tip-link l2 " + ok, "--tip-link: expected --robot FILE (a URDF robot) as well"},
      {"--robot " + panda + " --normalize --robot-out r.urdf " + ok, "--robot-out: expected a .json file"},
      {"--robot " + panda + " --dof 6 " + ok, "--dof: expected 7 (the joints of '" + panda + "'), got 6"},
      {"--robot " + panda + " --tip-link hand " + ok, panda + ": tip link 'hand' not found"},
      {"--robot light.urdf " + ok, "light.urdf: link 1 (l1): mass: expected a finite value > 0, got 0"},
      {"--robot fork.urdf " + ok, "fork.urdf: the tree branches at link 'b' into several chains"},
  };
  for (const auto& [args, message] : cases) {
    const std::string full = args + " --out out.csv";
    EXPECT_EQ(run(full), 1) << full;
    EXPECT_EQ(stderr_.rfind("dynkern simulate: error: " + message, 0), 0u) << full << "\n" << stderr_;
    EXPECT_EQ(std::count(stderr_.begin(), stderr_.end(), '\n'), 1) << stderr_;
    EXPECT_FALSE(fs::exists(path("out.csv"))) << full;
  }
  EXPECT_EQ(dir_.entries(), 2u);  // the two input files
}

}  // namespace
