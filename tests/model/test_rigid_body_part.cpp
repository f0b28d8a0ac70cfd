// The physics mean as a model part (RigidBodyPart, FitOptions::mean): on a
// noise-free 7-DOF arm with friction, 500 samples of slow trajectories, the
// mean predicts fast, new trajectories to 1e-8 (against the simulator's
// torques) while a cross-validated kernel alone does not; the mean alone
// equals identify's π evaluated through the regressor (Y·π, an evaluation
// independent of the part's RNEA); the model file round-trips it; the
// real-time predictor equals Model::predict; bad input is refused.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/identification/identify.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/model/predictor.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/selection/cv.hpp"
#include "identification/regressor_torques.hpp"
#include "identification/seven_dof_arm.hpp"
#include "support/temp_dir.hpp"

namespace {

using dynkern::FitOptions;
using dynkern::Index;
using dynkern::Matrix;
using dynkern::Model;
using dynkern::testing::relative_rms;

// The arm of tests/identification/seven_dof_arm.hpp, simulated once.
const dynkern::testing::SevenDofArm& arm() {
  static const dynkern::testing::SevenDofArm a(1000);
  return a;
}

FitOptions with_mean(const dynkern::RobotModel& robot) {
  FitOptions o;
  o.mean = dynkern::MeanOptions{robot, {}};
  return o;
}

dynkern::CvOptions small_cv() {
  dynkern::CvOptions cv;
  cv.kernel = dynkern::KernelType::Rbf;
  cv.folds = 3;
  return cv;
}

// A model with the mean and an rbf kernel on the residual, scaled inputs
// and standardised targets (so that the part's scaling path is exercised).
Model mean_and_kernel() {
  FitOptions o = with_mean(arm().robot);
  o.scale_inputs = true;
  o.standardize_targets = true;
  dynkern::CvOptions cv = small_cv();
  const dynkern::FitResult r = dynkern::fit_model_cv(arm().train.data, cv, o);
  EXPECT_EQ(r.status, dynkern::Status::Successful) << r.message;
  return r.model;
}

TEST(RigidBodyPart, MeanPredictsFastNewTrajectoriesWhereTheKernelAloneCannot) {
  const dynkern::FitResult mean = dynkern::fit_model(arm().train.data, with_mean(arm().robot));
  ASSERT_EQ(mean.status, dynkern::Status::Successful) << mean.message;
  ASSERT_EQ(mean.model.parts.size(), 1u);
  EXPECT_STREQ(dynkern::part_kind(mean.model.parts[0]), "rigid-body");
  ASSERT_TRUE(mean.mean.has_value());
  EXPECT_EQ(mean.mean->identification.fit.outcome, dynkern::ConsistencyOutcome::Completion);
  EXPECT_LT(relative_rms(mean.model.predict(arm().fast.data.X), arm().fast.data.tau), 1e-8);

  FitOptions kernel_only;
  kernel_only.scale_inputs = true;
  const dynkern::FitResult k = dynkern::fit_model_cv(arm().train.data, small_cv(), kernel_only);
  ASSERT_EQ(k.status, dynkern::Status::Successful) << k.message;
  EXPECT_GT(relative_rms(k.model.predict(arm().fast.data.X), arm().fast.data.tau), 0.05);

  // With the kernel on the (rounding-level) residual the mean's accuracy stays.
  EXPECT_LT(relative_rms(mean_and_kernel().predict(arm().fast.data.X), arm().fast.data.tau), 1e-7);
}

TEST(RigidBodyPart, MeanAloneEqualsIdentifysParametersThroughTheRegressor) {
  for (auto consistency : {dynkern::MeanConsistency::Physical, dynkern::MeanConsistency::None}) {
    FitOptions o = with_mean(arm().robot);
    o.mean->identify.consistency = consistency;
    o.mean->identify.terms = dynkern::MeanTerms::parse("rigid,viscous,coulomb");
    const dynkern::FitResult r = dynkern::fit_model(arm().train.data, o);
    ASSERT_EQ(r.status, dynkern::Status::Successful) << r.message;
    const dynkern::Identification id = dynkern::identify(arm().robot, arm().train.data, o.mean->identify);
    const Matrix reference = dynkern::testing::regressor_torques(arm().robot, arm().fast.data.X, id.parameters);
    EXPECT_LT(relative_rms(r.model.predict(arm().fast.data.X), reference), 1e-12);
    EXPECT_EQ(std::get<dynkern::RigidBodyPart>(r.model.parts[0]).parameters, id.parameters);
  }
}

TEST(RigidBodyPart, RoundTripsThroughTheModelFile) {
  dynkern::testing::TempDir dir;
  const dynkern::FitResult alone = dynkern::fit_model(arm().train.data, with_mean(arm().robot));
  for (const Model& m : {alone.model, mean_and_kernel()}) {
    save_model(dir.file("m.dkm"), m);
    const Model back = dynkern::load_model(dir.file("m.dkm"));
    ASSERT_EQ(back.parts.size(), m.parts.size());
    const auto& a = std::get<dynkern::RigidBodyPart>(m.parts.back());
    const auto& b = std::get<dynkern::RigidBodyPart>(back.parts.back());
    EXPECT_EQ(a.parameters, b.parameters);
    EXPECT_EQ(a.terms.to_string(), b.terms.to_string());
    EXPECT_EQ(a.robot.parameters(), b.robot.parameters());
    // The same arithmetic on the same numbers: bit for bit.
    const Matrix pa = m.predict(arm().fast.data.X), pb = back.predict(arm().fast.data.X);
    EXPECT_EQ(std::memcmp(pa.data(), pb.data(), sizeof(double) * static_cast<std::size_t>(pa.size())), 0);
  }
}

TEST(RigidBodyPart, PredictorEqualsModelPredict) {
  const dynkern::FitResult alone = dynkern::fit_model(arm().train.data, with_mean(arm().robot));
  for (const Model& m : {alone.model, mean_and_kernel()}) {
    dynkern::Predictor p(m);
    const Matrix batch = m.predict(arm().fast.data.X.topRows(200));
    Eigen::VectorXd tau(7);
    for (Index i = 0; i < 200; ++i) {
      const Eigen::VectorXd x = arm().fast.data.X.row(i).transpose();
      ASSERT_EQ(p.predict(x.data(), tau.data()), dynkern::Status::Successful);
      EXPECT_LE((tau - batch.row(i).transpose()).norm(), 1e-12 * (1.0 + batch.row(i).norm())) << "row " << i;
    }
  }
}

TEST(RigidBodyPart, BadInputIsRefused) {
  // A robot of another N than the data's.
  FitOptions o = with_mean(dynkern::random_robot(6, 21));
  EXPECT_THROW((void)dynkern::fit_model(arm().train.data, o), dynkern::InvalidArgument);
  // A part whose robot does not match the model, or with a wrong π.
  const dynkern::FitResult r = dynkern::fit_model(arm().train.data, with_mean(arm().robot));
  Model m = r.model;
  std::get<dynkern::RigidBodyPart>(m.parts[0]).parameters.resize(10);
  EXPECT_THROW(m.finalize(), dynkern::InvalidArgument);
  m = r.model;
  std::get<dynkern::RigidBodyPart>(m.parts[0]).parameters(3) = std::nan("");
  EXPECT_THROW(m.finalize(), dynkern::InvalidArgument);
  m = r.model;
  m.parts.push_back(m.parts[0]);  // two means on every joint
  EXPECT_THROW(m.finalize(), dynkern::InvalidArgument);
  // A format-1 payload may not hold a rigid-body part.
  dynkern::testing::TempDir dir;
  save_model(dir.file("m.dkm"), r.model);
  const std::string bytes = dynkern::testing::read_text(dir.file("m.dkm"));
  EXPECT_THROW((void)dynkern::parse_model_payload(1, bytes.substr(32), "v1"), dynkern::DataError);
  EXPECT_NO_THROW((void)dynkern::parse_model_payload(2, bytes.substr(32), "v2"));
}

}  // namespace
