// `dynkern identify` end to end: a 7-DOF arm simulated with friction on slow
// trajectories (`simulate --trajectory`), identified from 500 samples, whose
// written parameters predict new trajectories at 3× the speed; the URDF it
// writes; one-line errors that leave no file behind. The same for `fit
// --mean rbd`: with `--kernel none` its model predicts what identify's
// parameters predict (through the regressor), with a kernel it keeps that
// accuracy, and its bad input is refused the same way.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "dynkern/identification/parameters.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/robot/robot_file.hpp"
#include "identification/regressor_torques.hpp"
#include "support/cli.hpp"

namespace fs = std::filesystem;

namespace {

using dynkern::Index;
using dynkern::Matrix;
using dynkern::Vector;

class IdentifyCli : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return dir_.file(name); }
  dynkern::testing::CliResult run(const std::string& args) { return dynkern::testing::run_cli(dir_, args); }

  void SetUp() override {
    ASSERT_EQ(run("simulate --dof 7 --robot-seed 5 --robot-out robot.json --samples 500 --seed 1 --friction "
                  "--trajectory --trajectory-count 5 --trajectory-rate 20 --out train.csv")
                  .code,
              0);
    ASSERT_EQ(run("simulate --robot robot.json --samples 1000 --seed 2 --friction --trajectory --trajectory-count 5 "
                  "--trajectory-rate 60 --trajectory-band 0.3,3 --qd-range -6,6 --qdd-range -36,36 --out fast.csv")
                  .code,
              0);
  }

  // `args` fails with one line "dynkern <command>: error: ..." and leaves none of `files`.
  void expect_one_line_error(const std::string& args, const std::string& command,
                             std::initializer_list<const char*> files) {
    const dynkern::testing::CliResult r = run(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_EQ(r.err.rfind("dynkern " + command + ": error: ", 0), 0u) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    for (const char* f : files) EXPECT_FALSE(fs::exists(path(f))) << args << ": " << f;
  }

  dynkern::testing::TempDir dir_;
};

// π by name from identify's report (all 91 columns).
Vector parameters_of(const nlohmann::json& j) {
  Vector pi(91);
  for (Index k = 0; k < 91; ++k) pi(k) = j["parameters"][dynkern::standard_parameter_name(7, k)].get<double>();
  return pi;
}

double relative_rms(const dynkern::RobotModel& robot, const Vector& pi, const dynkern::Dataset& d) {
  return dynkern::testing::relative_rms(dynkern::testing::regressor_torques(robot, d.X, pi), d.tau);
}

TEST_F(IdentifyCli, WrittenParametersPredictFastNewTrajectories) {
  const dynkern::testing::CliResult r =
      run("identify --data train.csv --robot robot.json --out params.json --urdf-out identified.urdf");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("7 of 7 links physically consistent"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(dynkern::testing::read_text(path("params.json")));
  EXPECT_EQ(j["outcome"], "completion");
  EXPECT_EQ(j["physically_consistent"], true);
  EXPECT_EQ(j["links"].size(), 7u);
  EXPECT_EQ(j["friction"].size(), 7u);
  EXPECT_GT(j["condition_number"].get<double>(), 1.0);
  for (const auto& b : j["base_parameters"]) {
    EXPECT_TRUE(b.contains("combination") && b.contains("standard_error"));
  }
  // π by name (all 91 columns by default), its predictions on the fast set.
  const Vector pi = parameters_of(j);
  const dynkern::RobotModel robot = dynkern::load_robot(path("robot.json"));
  const dynkern::Dataset fast = dynkern::read_dataset_csv(path("fast.csv"), dynkern::TauColumns::Required);
  EXPECT_LT(relative_rms(robot, pi, fast), 1e-8);
  // The URDF holds the same inertials (offsets are not part of URDF, and are ~0 here).
  const dynkern::RobotModel urdf = dynkern::load_robot(path("identified.urdf"));
  ASSERT_EQ(urdf.dof(), 7);
  Vector pu = urdf.parameters();
  EXPECT_LT(relative_rms(robot, pu, fast), 1e-6);

  const dynkern::testing::CliResult none = run("identify --data train.csv --robot robot.json --out none.json "
                                               "--mean-consistency none --mean-terms rigid,viscous,coulomb");
  ASSERT_EQ(none.code, 0) << none.err;
  const nlohmann::json k = nlohmann::json::parse(dynkern::testing::read_text(path("none.json")));
  EXPECT_EQ(k["outcome"], "least-squares");
  EXPECT_FALSE(k["parameters"].contains("joint1.offset"));
}

TEST_F(IdentifyCli, BadInputIsOneLineAndWritesNothing) {
  ASSERT_EQ(run("simulate --dof 6 --robot-seed 1 --samples 50 --seed 3 --out six.csv").code, 0);
  const char* cases[] = {
      "identify --data train.csv --robot robot.json --out o.json --urdf-out o.urdf --mean-terms rigid,foo",
      "identify --data train.csv --robot robot.json --out o.json --urdf-out o.urdf --mean-consistency maybe",
      "identify --data train.csv --robot robot.json --out o.json --urdf-out o.urdf --mean-prior cad",
      "identify --data six.csv --robot robot.json --out o.json --urdf-out o.urdf",
      "identify --data missing.csv --robot robot.json --out o.json --urdf-out o.urdf",
      "identify --data train.csv --robot missing.json --out o.json --urdf-out o.urdf",
  };
  for (const char* args : cases) expect_one_line_error(args, "identify", {"o.json", "o.urdf"});
}

TEST_F(IdentifyCli, FitWithTheMeanAlonePredictsWhatIdentifysParametersPredict) {
  ASSERT_EQ(run("identify --data train.csv --robot robot.json --out params.json").code, 0);
  const dynkern::testing::CliResult fit =
      run("fit --data train.csv --robot robot.json --mean rbd --kernel none --model mean.dkm");
  ASSERT_EQ(fit.code, 0) << fit.err;
  EXPECT_NE(fit.out.find("rigid-body mean"), std::string::npos) << fit.out;
  ASSERT_EQ(run("predict --model mean.dkm --data fast.csv --out mean.csv").code, 0);
  const dynkern::RobotModel robot = dynkern::load_robot(path("robot.json"));
  const dynkern::Dataset fast = dynkern::read_dataset_csv(path("fast.csv"), dynkern::TauColumns::Required);
  const Matrix predicted = dynkern::testing::read_predictions(path("mean.csv"), 7);
  const Vector pi = parameters_of(nlohmann::json::parse(dynkern::testing::read_text(path("params.json"))));
  const Matrix reference = dynkern::testing::regressor_torques(robot, fast.X, pi);
  ASSERT_EQ(predicted.rows(), reference.rows());
  EXPECT_LT(dynkern::testing::relative_rms(predicted, reference), 1e-12);
  EXPECT_LT(dynkern::testing::relative_rms(predicted, fast.tau), 1e-8);

  // With a cross-validated kernel on the residual the accuracy stays.
  const dynkern::testing::CliResult both =
      run("fit --data train.csv --robot robot.json --mean rbd --kernel rbfs --cv 3 --model both.dkm");
  ASSERT_EQ(both.code, 0) << both.err;
  ASSERT_EQ(run("predict --model both.dkm --data fast.csv --out both.csv").code, 0);
  EXPECT_LT(dynkern::testing::relative_rms(dynkern::testing::read_predictions(path("both.csv"), 7), fast.tau), 1e-7);
}

// The values of a CSV with a header line, row by row.
std::vector<std::vector<double>> csv_values(const std::string& text, std::string& header) {
  std::istringstream in(text);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// predict --std / --interval on models with the physics mean fitted with
// --store-variance (alone and under a kernel) write the library's
// predict_with_std; the model without it is refused (the hostile CLI row).
TEST_F(IdentifyCli, PredictStdOnThePhysicsMeanFittedWithStoreVariance) {
  ASSERT_EQ(run("simulate --robot robot.json --samples 400 --seed 3 --friction --noise 0.05 --out noisy.csv").code, 0);
  const dynkern::Dataset fast = dynkern::read_dataset_csv(path("fast.csv"), dynkern::TauColumns::Required);
  for (const char* kernel : {"none", "rbfs --sigma 2 --lambda 1e-2 --scale-inputs --standardize-targets"}) {
    SCOPED_TRACE(kernel);
    const dynkern::testing::CliResult fit = run(std::string("fit --data noisy.csv --robot robot.json --mean rbd "
                                                            "--store-variance --model mv.dkm --kernel ") + kernel);
    ASSERT_EQ(fit.code, 0) << fit.err;
    const dynkern::testing::CliResult pred = run("predict --model mv.dkm --data fast.csv --std --interval 0.95 --out mv.csv");
    ASSERT_EQ(pred.code, 0) << pred.err;
    std::string header;
    const std::vector<std::vector<double>> rows = csv_values(dynkern::testing::read_text(path("mv.csv")), header);
    EXPECT_EQ(header.rfind("tau1,tau2,tau3,tau4,tau5,tau6,tau7,std1,", 0), 0u) << header;
    EXPECT_NE(header.find(",hi7"), std::string::npos) << header;
    const dynkern::PredictionWithStd want = dynkern::load_model(path("mv.dkm")).predict_with_std(fast.X);
    ASSERT_EQ(want.status, dynkern::Status::Successful) << want.message;
    ASSERT_EQ(rows.size(), static_cast<std::size_t>(fast.size()));
    for (Index i = 0; i < fast.size(); ++i) {
      const std::vector<double>& r = rows[static_cast<std::size_t>(i)];
      ASSERT_EQ(r.size(), 28u);
      for (int j = 0; j < 7; ++j) {
        EXPECT_EQ(r[static_cast<std::size_t>(j)], want.mean(i, j));
        EXPECT_EQ(r[static_cast<std::size_t>(7 + j)], want.std(i, j));
        EXPECT_GT(want.std(i, j), 0.0);
      }
    }
  }
}

TEST_F(IdentifyCli, FitMeanBadInputIsOneLineAndWritesNothing) {
  ASSERT_EQ(run("simulate --dof 6 --robot-seed 1 --samples 50 --seed 3 --robot-out six.json --out six.csv").code, 0);
  const char* cases[] = {
      "fit --data train.csv --mean rbd --kernel none --model m.dkm",                       // no --robot
      "fit --data train.csv --robot six.json --mean rbd --kernel none --model m.dkm",      // N = 6 against 7
      "fit --data train.csv --robot six.json --mean rbd --kernel rbfs --cv 3 --model m.dkm",
      "fit --data train.csv --robot robot.json --kernel rbfs --lambda 1e-3 --model m.dkm",  // --robot without --mean
      "fit --data train.csv --kernel none --model m.dkm",                                  // no kernel, no mean
      "fit --data train.csv --robot robot.json --mean cad --kernel none --model m.dkm",
      "fit --data train.csv --robot robot.json --mean rbd --kernel none --mean-terms rigid,foo --model m.dkm",
      "fit --data train.csv --robot robot.json --mean rbd --kernel none --lambda 1 --model m.dkm",
      "fit --data train.csv --kernel rbfs --lambda 1e-3 --mean-prior nominal --model m.dkm",
      "fit --data train.csv --kernel rbfs --lambda 1e-3 --mean-fit backfit --model m.dkm",  // --mean-fit without --mean
      "fit --data train.csv --robot robot.json --mean rbd --kernel rbfs --lambda 1e-3 --mean-fit both --model m.dkm",
  };
  for (const char* args : cases) expect_one_line_error(args, "fit", {"m.dkm"});
}

// --mean-fit: the default fits the mean and the kernel jointly, `backfit`
// keeps identify's π under the kernel; the two are different models on noisy
// data, and the back-fit's mean is the mean alone's (`--kernel none`).
TEST_F(IdentifyCli, MeanFitJointByDefaultBackfitKeepsIdentifysParameters) {
  ASSERT_EQ(run("simulate --robot robot.json --samples 300 --seed 3 --friction --noise 0.05 --trajectory "
                "--trajectory-count 3 --trajectory-rate 20 --out noisy.csv")
                .code,
            0);
  const std::string kernel = " --kernel rbfs --sigma 2 --lambda 1e-2 --scale-inputs";
  ASSERT_EQ(run("fit --data noisy.csv --robot robot.json --mean rbd --kernel none --model alone.dkm").code, 0);
  const dynkern::testing::CliResult joint = run("fit --data noisy.csv --robot robot.json --mean rbd --model joint.dkm" + kernel);
  ASSERT_EQ(joint.code, 0) << joint.err;
  ASSERT_EQ(run("fit --data noisy.csv --robot robot.json --mean rbd --mean-fit backfit --model back.dkm" + kernel).code, 0);
  const auto mean_parameters = [&](const std::string& file) {
    const dynkern::Model m = dynkern::load_model(path(file));
    return std::get<dynkern::RigidBodyPart>(m.parts.back()).parameters;
  };
  const Vector alone = mean_parameters("alone.dkm");
  EXPECT_EQ(mean_parameters("back.dkm"), alone);
  EXPECT_GT((mean_parameters("joint.dkm") - alone).norm(), 1e-6 * alone.norm());
  const nlohmann::json info = nlohmann::json::parse(dynkern::load_model(path("joint.dkm")).info_json);
  EXPECT_EQ(info["mean"]["fitting"], "joint");
  EXPECT_EQ(nlohmann::json::parse(dynkern::load_model(path("back.dkm")).info_json)["mean"]["fitting"], "backfit");
}

}  // namespace
