// Identification of robots through the robot module's regressor: the
// planar arm's base parameters against the closed form, the accumulation
// against explicit stacking (and bitwise across thread counts), and a
// 7-DOF simulated arm with friction whose identified model predicts fast,
// new trajectories.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/symmetric_eigen.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/identification/identify.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/regressor.hpp"
#include "dynkern/robot/robot_urdf.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/sampling.hpp"
#include "identification/planar_arm.hpp"
#include "identification/pseudo_inertia.hpp"
#include "identification/regressor_torques.hpp"
#include "identification/seven_dof_arm.hpp"

namespace {

using dynkern::Index;
using dynkern::Matrix;
using dynkern::Vector;

dynkern::RobotModel planar_dh(const dynkern::testing::PlanarArm& arm) {
  std::vector<dynkern::LinkParameters> links(2);
  links[0].a = arm.a1;
  links[1].a = arm.a2;
  return dynkern::RobotModel(links, Eigen::Vector3d(0, -arm.g0, 0));
}

// The robot module's regressor of the DH planar arm (parameters in the
// general chain's link frames, at the joints) is the closed form's, so its
// base parameters are the closed-form combinations A … F.
TEST(RobotBaseParameters, PlanarArmRegressorIsTheClosedForm) {
  dynkern::testing::PlanarArm arm;
  arm.frames = dynkern::testing::PlanarArm::Frames::Proximal;
  const dynkern::RobotModel robot = planar_dh(arm);
  dynkern::RneaWorkspace ws(robot);
  const Matrix x = dynkern::testing::planar_states(20, 3);
  for (Index s = 0; s < x.rows(); ++s) {
    const Eigen::RowVectorXd r = x.row(s);
    Matrix y(2, 26);
    dynkern::regressor(robot, ws, r.segment(0, 2).transpose(), r.segment(2, 2).transpose(), r.segment(4, 2).transpose(), y);
    const Matrix closed = arm.regressor(r.data(), r.data() + 2, r.data() + 4);
    EXPECT_LT((y - closed).norm(), 1e-12 * closed.norm()) << "state " << s;
  }
  const dynkern::BaseParameters base = dynkern::robot_base_parameters(robot, dynkern::MeanTerms{}.columns(2));
  EXPECT_EQ(base.rank(), 12);
  // β = E·π spans the closed form's rows on the rigid part.
  const Matrix e = base.combination();
  Matrix both(e.rows() + 6, 20);
  both << e.leftCols(20), arm.combinations().leftCols(20);
  EXPECT_EQ(Eigen::FullPivLU<Matrix>(both).setThreshold(1e-10).rank(), 6);
}

TEST(AccumulateNormalEquations, EqualsStackingAndIsBitwiseAtAnyThreadCount) {
  const dynkern::RobotModel robot = dynkern::random_robot(4, 5);
  dynkern::SimulationOptions sim;
  sim.friction = true;
  const dynkern::SimulatedData d = dynkern::simulate(robot, 9000, 6, {}, sim);  // > 2 chunks of 4096 rows
  dynkern::set_num_threads(1);
  const std::vector<dynkern::NormalEquations> one = dynkern::accumulate_normal_equations(robot, d.data.X, d.data.tau, {}, 3);
  dynkern::set_num_threads(2);
  const std::vector<dynkern::NormalEquations> two = dynkern::accumulate_normal_equations(robot, d.data.X, d.data.tau, {}, 3);
  dynkern::set_num_threads(0);
  ASSERT_EQ(one.size(), 3u);
  for (std::size_t b = 0; b < 3; ++b) {
    EXPECT_EQ(one[b].samples(), two[b].samples());
    for (int j = 0; j < 4; ++j) EXPECT_TRUE((one[b].gram(j).array() == two[b].gram(j).array()).all());
    EXPECT_TRUE((one[b].rhs().array() == two[b].rhs().array()).all());
  }
  // Block 1 (rows 3000 … 5999) against its explicitly stacked regressor.
  dynkern::RneaWorkspace ws(robot);
  Matrix y(3000 * 4, 52);
  for (Index s = 0; s < 3000; ++s) {
    const Eigen::RowVectorXd r = d.data.X.row(3000 + s);
    Matrix ys(4, 52);
    dynkern::regressor(robot, ws, r.segment(0, 4).transpose(), r.segment(4, 4).transpose(), r.segment(8, 4).transpose(), ys);
    y.middleRows(4 * s, 4) = ys;
  }
  Vector t(3000 * 4);
  for (Index s = 0; s < 3000; ++s) t.segment(4 * s, 4) = d.data.tau.row(3000 + s).transpose();
  const dynkern::LeastSquaresProblem q = one[1].stacked();
  EXPECT_EQ(one[1].samples(), 3000);
  EXPECT_LT((q.gram - y.transpose() * y).norm(), 1e-12 * q.gram.norm());
  EXPECT_LT((q.rhs - y.transpose() * t).norm(), 1e-12 * q.rhs.norm());
  EXPECT_THROW(dynkern::accumulate_normal_equations(robot, d.data.X, d.data.tau, {}, 0), std::invalid_argument);
}

double relative_rms(const dynkern::RobotModel& robot, const Vector& pi, const dynkern::Dataset& data) {
  return dynkern::testing::relative_rms(dynkern::testing::regressor_torques(robot, data.X, pi), data.tau);
}

// 500 noise-free samples of slow trajectories of a 7-DOF arm with friction;
// the model predicts new trajectories at 3× the speed (frequencies ×3,
// velocity and acceleration ranges ×3 and ×9) to 1e-8, consistent or not.
TEST(Identify, SevenDofModelPredictsFastNewTrajectories) {
  const dynkern::testing::SevenDofArm arm;
  const dynkern::RobotModel& robot = arm.robot;
  const dynkern::SimulatedData& train = arm.train;
  const dynkern::SimulatedData& test = arm.fast;

  std::vector<Vector> identified;
  for (auto consistency : {dynkern::MeanConsistency::Physical, dynkern::MeanConsistency::None}) {
    dynkern::IdentifyOptions o;
    o.consistency = consistency;
    const dynkern::Identification id = dynkern::identify(robot, train.data, o);
    ASSERT_EQ(id.status, dynkern::Status::Successful) << id.message;
    EXPECT_LT(relative_rms(robot, id.parameters, test.data), 1e-8);
    identified.push_back(id.parameters);
    // The identified robot's own dynamics (Newton–Euler with π̂) agree.
    dynkern::RneaWorkspace ws(id.robot);
    const Eigen::RowVectorXd r = test.data.X.row(0);
    Vector tau(7);
    dynkern::rnea(id.robot, ws, r.segment(0, 7).transpose(), r.segment(7, 7).transpose(), r.segment(14, 7).transpose(), tau);
    dynkern::add_friction_torques(id.robot, r.segment(7, 7).transpose(), tau);
    EXPECT_LT((tau - test.data.tau.row(0).transpose()).norm(), 1e-7 * test.data.tau.row(0).norm());
    if (consistency == dynkern::MeanConsistency::Physical) {
      EXPECT_EQ(id.fit.outcome, dynkern::ConsistencyOutcome::Completion);
      for (bool b : id.fit.link_consistent) EXPECT_TRUE(b);
      id.robot.check_physical();
    }
  }
  // The consistent completion predicts what least squares predicts, to rounding.
  const Matrix ls = dynkern::testing::regressor_torques(robot, test.data.X, identified[1]);
  EXPECT_LT(dynkern::testing::relative_rms(dynkern::testing::regressor_torques(robot, test.data.X, identified[0]), ls),
            1e-11);
}

// With noise the least-squares base parameters of a real robot still have a
// consistent completion; the default fit predicts exactly what least squares
// predicts, on the training states and on new ones.
TEST(Identify, NoisySevenDofCompletionKeepsLeastSquaresPredictions) {
  const dynkern::RobotModel robot = dynkern::random_robot(7, 24);
  dynkern::SimulationOptions sim;
  sim.friction = true;
  sim.noise = 0.05;
  const dynkern::SimulatedData train = dynkern::simulate(robot, 3000, 25, {}, sim);
  const dynkern::SimulatedData other = dynkern::simulate(robot, 500, 26, {}, sim);
  dynkern::IdentifyOptions o;
  const dynkern::Identification consistent = dynkern::identify(robot, train.data, o);
  o.consistency = dynkern::MeanConsistency::None;
  const dynkern::Identification plain = dynkern::identify(robot, train.data, o);
  ASSERT_EQ(consistent.fit.outcome, dynkern::ConsistencyOutcome::Completion);
  for (bool b : consistent.fit.link_consistent) EXPECT_TRUE(b);
  for (const dynkern::Dataset* d : {&train.data, &other.data}) {
    const Matrix ls = dynkern::testing::regressor_torques(robot, d->X, plain.parameters);
    EXPECT_LT(dynkern::testing::relative_rms(dynkern::testing::regressor_torques(robot, d->X, consistent.parameters), ls),
              1e-11);
  }
}

// The smallest eigenvalue of link i's pseudo-inertia (pseudo_inertia.hpp).
double pseudo_inertia_min_eigenvalue(const Vector& pi, int link) {
  return dynkern::detail::symmetric_eigen<Eigen::Matrix4d>(dynkern::testing::pseudo_inertia(pi.segment(10 * link, 10)))
      .values(0);
}

// Plain least squares, independently of the library's normal equations and
// base parameters: the minimum-norm solution of the stacked regressor.
Vector stacked_least_squares(const dynkern::RobotModel& robot, const dynkern::Dataset& data) {
  const int n = robot.dof();
  dynkern::RneaWorkspace ws(robot);
  Matrix y(data.X.rows() * n, dynkern::parameter_count(n)), ys(n, dynkern::parameter_count(n));
  Vector t(data.X.rows() * n);
  for (Index s = 0; s < data.X.rows(); ++s) {
    const Eigen::RowVectorXd r = data.X.row(s);
    dynkern::regressor(robot, ws, r.segment(0, n).transpose(), r.segment(n, n).transpose(),
                       r.segment(2 * n, n).transpose(), ys);
    y.middleRows(n * s, n) = ys;
    t.segment(n * s, n) = data.tau.row(s).transpose();
  }
  return Eigen::CompleteOrthogonalDecomposition<Matrix>(y).solve(t);
}

// Noise-free data of robots whose friction lies on the constraint's
// boundary (ur5.urdf: no <dynamics>, so viscous = Coulomb = 0; panda.urdf:
// damping 0) and of a robot with positive friction: least squares returns
// the zero coefficients to ±rounding, so only a boundary point completes
// its base parameters. The consistent fit must still predict what least
// squares predicts, to rounding, on the training states and on new ones,
// with every pseudo-inertia PSD and every friction coefficient ≥ 0.
class BoundaryRobot : public ::testing::TestWithParam<const char*> {};

TEST_P(BoundaryRobot, ConsistentFitEqualsLeastSquaresOnTheBoundary) {
  const std::string name = GetParam();
  const dynkern::RobotModel robot =
      name == "random7" ? dynkern::random_robot(7, 21)
                        : dynkern::load_robot_urdf(std::string(DYNKERN_SOURCE_DIR) + "/robots/" + name + ".urdf");
  const int n = robot.dof();
  dynkern::SimulationOptions sim;
  sim.friction = true;
  dynkern::StateSampling slow = dynkern::joint_sampling(robot);
  slow.mode = dynkern::SamplingMode::Trajectory;
  slow.trajectory.count = 5;
  slow.trajectory.rate = 20.0;
  slow.trajectory.band = {0.05, 0.5};
  slow.qd = {-0.6, 0.6};
  slow.qdd = {-1.0, 1.0};
  const dynkern::SimulatedData train = dynkern::simulate(robot, 500, 1, slow, sim);
  const dynkern::SimulatedData other = dynkern::simulate(robot, 300, 3, dynkern::joint_sampling(robot), sim);

  const dynkern::Identification id = dynkern::identify(robot, train.data);
  ASSERT_EQ(id.status, dynkern::Status::Successful) << id.message;
  EXPECT_EQ(id.fit.outcome, dynkern::ConsistencyOutcome::Completion);
  for (int i = 0; i < n; ++i)
    EXPECT_GE(pseudo_inertia_min_eigenvalue(id.parameters, i), 0.0) << name << " link " << i + 1;
  const Vector ls = stacked_least_squares(robot, train.data);
  int zero_friction = 0;
  for (int j = 0; j < n; ++j) {
    for (auto term : {dynkern::FrictionTerm::Viscous, dynkern::FrictionTerm::Coulomb}) {
      const Index k = dynkern::friction_parameter_index(n, j, term);
      EXPECT_GE(id.parameters(k), 0.0) << name << " joint " << j + 1;
      if (std::abs(ls(k)) < 1e-9) ++zero_friction;
    }
  }
  // The robots with zero friction put least squares on the boundary.
  if (name == "ur5") {
    EXPECT_EQ(zero_friction, 2 * n);
  } else if (name == "panda") {
    EXPECT_EQ(zero_friction, n);
  }
  for (const dynkern::Dataset* d : {&train.data, &other.data}) {
    const Matrix expected = dynkern::testing::regressor_torques(robot, d->X, ls);
    const Matrix got = dynkern::testing::regressor_torques(robot, d->X, id.parameters);
    EXPECT_LT(dynkern::testing::relative_rms(got, expected), 1e-9) << name;
    EXPECT_LT(dynkern::testing::relative_rms(got, d->tau), 1e-9) << name << " against the simulator";
  }
}

INSTANTIATE_TEST_SUITE_P(ZeroAndPositiveFriction, BoundaryRobot, ::testing::Values("ur5", "panda", "random7"));

// The nominal prior with CV: on noise-free data of the nominal robot the
// completion closest to the nominal parameters is the robot itself.
TEST(Identify, NominalPriorRecoversTheRobot) {
  const dynkern::RobotModel robot = dynkern::random_robot(3, 31);
  dynkern::SimulationOptions sim;
  sim.friction = true;
  const dynkern::SimulatedData train = dynkern::simulate(robot, 400, 32, {}, sim);
  dynkern::IdentifyOptions o;
  o.prior = dynkern::MeanPrior::Nominal;
  const dynkern::Identification id = dynkern::identify(robot, train.data, o);
  ASSERT_EQ(id.status, dynkern::Status::Successful) << id.message;
  EXPECT_EQ(id.cv_errors.size(), o.ridge_grid.size());
  EXPECT_EQ(id.fit.outcome, dynkern::ConsistencyOutcome::Completion);
  const Vector pi = robot.parameters();
  EXPECT_LT((id.parameters - pi).norm(), 1e-6 * pi.norm());
  const std::string json = dynkern::identification_to_json(id);
  EXPECT_NE(json.find("\"base_parameters\""), std::string::npos);
  EXPECT_NE(json.find("\"outcome\": \"completion\""), std::string::npos);
}

TEST(Identify, RejectsMismatchedData) {
  const dynkern::RobotModel robot = dynkern::random_robot(3, 41);
  const dynkern::SimulatedData d = dynkern::simulate(dynkern::random_robot(2, 42), 50, 43, {}, {});
  EXPECT_THROW(dynkern::identify(robot, d.data), std::invalid_argument);
  dynkern::Dataset no_tau = dynkern::simulate(robot, 50, 44, {}, {}).data;
  no_tau.tau.resize(0, 0);
  EXPECT_THROW(dynkern::identify(robot, no_tau), std::invalid_argument);
}

}  // namespace
