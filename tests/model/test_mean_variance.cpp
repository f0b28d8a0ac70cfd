// The predictive variance of the physics mean (RigidBodyPart, issue 17):
// Σ_β against a dense computation written here (the regressor stacked over
// the training rows, the covariance formed with explicit Eigen inverses), the
// latent variance of the mean alone against diag(Y_j Σ Y_jᵀ) of that
// covariance, the combination with a kernel part (latent variances add, the
// kernel's noise), calibration on noisy data of a robot the mean's model
// class describes exactly, the growth of the latent std on fast states, the
// model file, and the real-time predictor against the batch path.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/model/predictor.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/regressor.hpp"
#include "support/temp_dir.hpp"

namespace dynkern {
namespace {

constexpr int kMeanVarDof = 3;

// Noisy uniform states of a 3-DOF random robot with friction (the mean's
// model class: rigid body + viscous + Coulomb + offset), noise σ in N·m.
SimulatedData mean_var_data(const RobotModel& robot, Index n, std::uint64_t seed, double noise, double speed = 1.0) {
  StateSampling sampling;
  sampling.qd = {-2.0 * speed, 2.0 * speed};
  sampling.qdd = {-4.0 * speed * speed, 4.0 * speed * speed};
  SimulationOptions sim;
  sim.friction = true;
  sim.noise = noise;
  return simulate(robot, n, seed, sampling, sim);
}

FitOptions mean_var_options(const RobotModel& robot, bool store = true) {
  FitOptions o;
  o.mean = MeanOptions{robot, {}};
  o.mean->fitting = dynkern::MeanFitting::Backfit;  // the identification's Σ_β (the joint fit's: test_joint_mean.cpp)
  o.store_variance = store;
  return o;
}

// The mean with an exact rbfs part on its residual, scaled inputs and
// standardised targets (so that the variance goes through both scalings).
FitOptions mean_var_kernel_options(const RobotModel& robot) {
  FitOptions o = mean_var_options(robot);
  o.scale_inputs = o.standardize_targets = true;
  JointSpec spec;
  spec.kernel.type = KernelType::Rbfs;
  spec.kernel.sigma = 2.0;
  spec.lambda = 1e-2;
  o.joints = {spec};
  return o;
}

// Joint j's regressor rows (n × 13N) over the rows of X, by the robot module's regressor.
std::vector<Matrix> mean_var_regressor_rows(const RobotModel& robot, const Matrix& X) {
  const int n = robot.dof();
  std::vector<Matrix> rows(static_cast<std::size_t>(n), Matrix(X.rows(), parameter_count(n)));
  RneaWorkspace ws(robot);
  Matrix y(n, parameter_count(n));
  for (Index s = 0; s < X.rows(); ++s) {
    const Vector x = X.row(s).transpose();
    regressor(robot, ws, x.segment(0, n), x.segment(n, n), x.segment(2 * n, n), y);
    for (int j = 0; j < n; ++j) rows[static_cast<std::size_t>(j)].row(s) = y.row(j);
  }
  return rows;
}

// The dense reference of Identification::base_covariance: Y_j restricted to
// the base columns, σ̂_j² from the residual of the fitted π, A and Σ with
// explicit inverses (joint weights w, relative ridge mu).
struct MeanVarReference {
  Matrix covariance;
  Vector residual_variance;
};

MeanVarReference mean_var_reference(const RigidBodyPart& part, const Dataset& train, const Vector& w, double mu) {
  const int n = train.dof;
  const std::vector<Matrix> y = mean_var_regressor_rows(part.robot, train.X);
  const Index b = static_cast<Index>(part.covariance_columns.size());
  MeanVarReference ref;
  ref.residual_variance.resize(n);
  Matrix a = Matrix::Zero(b, b);
  std::vector<Matrix> yb;
  Vector rss(n);
  for (int j = 0; j < n; ++j) {
    const Matrix& yj = y[static_cast<std::size_t>(j)];
    rss(j) = (train.tau.col(j) - yj * part.parameters).squaredNorm();
    yb.push_back(yj(Eigen::all, part.covariance_columns));
    a += w(j) * w(j) * yb.back().transpose() * yb.back();
  }
  const double s = a.trace() / static_cast<double>(b);
  a.diagonal().array() += mu * s;
  const Matrix ainv = a.inverse();
  // σ̂_j² with joint j's share of the hat matrix: n − tr(w_j² Y_j A⁻¹ Y_jᵀ).
  double weighted_rss = 0.0;
  Matrix m = Matrix::Zero(b, b);
  for (int j = 0; j < n; ++j) {
    const Matrix& yj = yb[static_cast<std::size_t>(j)];
    const double h = w(j) * w(j) * (yj * ainv * yj.transpose()).trace();
    ref.residual_variance(j) = rss(j) / (static_cast<double>(train.size()) - h);
    m += std::pow(w(j), 4) * ref.residual_variance(j) * yj.transpose() * yj;
    weighted_rss += w(j) * w(j) * rss(j);
  }
  m.diagonal().array() += mu * s * weighted_rss / static_cast<double>(n * train.size() - b);
  ref.covariance = ainv * m * ainv;
  return ref;
}

const RigidBodyPart& mean_part(const Model& model) { return *model.parts_of<RigidBodyPart>().front(); }

TEST(MeanVariance, CovarianceEqualsTheDenseFormula) {
  const RobotModel robot = random_robot(kMeanVarDof, 31);
  const SimulatedData sim = mean_var_data(robot, 300, 32, 0.05);
  struct Setting {
    Vector weights;
    double ridge;
  };
  for (const Setting& s : {Setting{Vector::Ones(kMeanVarDof), 0.0}, Setting{Vector::LinSpaced(kMeanVarDof, 0.5, 2.0), 1e-3}}) {
    SCOPED_TRACE("ridge " + std::to_string(s.ridge));
    FitOptions o = mean_var_options(robot);
    o.mean->identify.ridge = s.ridge;
    if (s.ridge > 0.0) o.mean->identify.joint_weights = s.weights;
    const FitResult r = fit_model(sim.data, o);
    ASSERT_EQ(r.status, Status::Successful) << r.message;
    ASSERT_TRUE(r.model.has_variance());
    const RigidBodyPart& part = mean_part(r.model);
    // The columns are a basis of the regressor's column space over the data.
    const std::vector<Matrix> y = mean_var_regressor_rows(robot, sim.data.X);
    Matrix stacked(kMeanVarDof * sim.data.size(), parameter_count(kMeanVarDof));
    for (int j = 0; j < kMeanVarDof; ++j) stacked.middleRows(j * sim.data.size(), sim.data.size()) = y[static_cast<std::size_t>(j)];
    const Index b = static_cast<Index>(part.covariance_columns.size());
    EXPECT_EQ(Eigen::FullPivHouseholderQR<Matrix>(stacked).rank(), b);
    EXPECT_EQ(Eigen::FullPivHouseholderQR<Matrix>(stacked(Eigen::all, part.covariance_columns)).rank(), b);

    const MeanVarReference ref = mean_var_reference(part, sim.data, s.weights, s.ridge);
    EXPECT_LT((part.covariance - ref.covariance).norm(), 1e-10 * ref.covariance.norm());
    for (int j = 0; j < kMeanVarDof; ++j) {
      EXPECT_NEAR(part.residual_variance[static_cast<std::size_t>(j)], ref.residual_variance(j), 1e-10 * ref.residual_variance(j));
      // The simulated noise (n = 300: σ̂²'s relative sd √(2/300) ≈ 0.08); the ridge biases the fit.
      if (s.ridge == 0.0) {
        EXPECT_NEAR(ref.residual_variance(j), 0.05 * 0.05, 0.3 * 0.05 * 0.05);
      }
    }
  }
}

TEST(MeanVariance, MeanAloneLatentIsTheDiagonalOfYSigmaYt) {
  const RobotModel robot = random_robot(kMeanVarDof, 33);
  const SimulatedData sim = mean_var_data(robot, 200, 34, 0.1);
  const FitResult r = fit_model(sim.data, mean_var_options(robot));
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  const RigidBodyPart& part = mean_part(r.model);
  const MeanVarReference ref = mean_var_reference(part, sim.data, Vector::Ones(kMeanVarDof), 0.0);
  const Matrix X = mean_var_data(robot, 40, 35, 0.0, 2.0).data.X;
  const std::vector<Matrix> y = mean_var_regressor_rows(robot, X);
  const PredictionWithStd latent = r.model.predict_with_std(X, Uncertainty::Latent);
  const PredictionWithStd predictive = r.model.predict_with_std(X, Uncertainty::Predictive);
  ASSERT_EQ(latent.status, Status::Successful) << latent.message;
  EXPECT_TRUE(latent.mean == r.model.predict(X));
  for (int j = 0; j < kMeanVarDof; ++j) {
    const Matrix yb = y[static_cast<std::size_t>(j)](Eigen::all, part.covariance_columns);
    const Vector want = (yb * ref.covariance * yb.transpose()).diagonal();
    EXPECT_NEAR(r.model.noise_variance()[j], ref.residual_variance(j), 1e-10 * ref.residual_variance(j));
    EXPECT_TRUE(std::isnan(r.model.signal_variance()[j]));
    for (Index i = 0; i < X.rows(); ++i) {
      EXPECT_NEAR(latent.std(i, j) * latent.std(i, j), want(i), 1e-9 * want(i)) << "row " << i << " joint " << j;
      EXPECT_NEAR(predictive.std(i, j) * predictive.std(i, j), want(i) + ref.residual_variance(j),
                  1e-9 * (want(i) + ref.residual_variance(j)));
    }
  }
}

// The model of the parts of `model` for which keep(part) holds, with its scalings.
template <class Keep>
Model mean_var_sub_model(const Model& model, Keep keep) {
  Model sub = model;
  sub.parts.clear();
  for (const ModelPart& p : model.parts) {
    if (keep(p)) sub.parts.push_back(p);
  }
  return sub;
}

TEST(MeanVariance, WithAKernelLatentVariancesAddAndTheNoiseIsTheKernels) {
  const RobotModel robot = random_robot(kMeanVarDof, 36);
  const SimulatedData sim = mean_var_data(robot, 150, 37, 0.05);
  const FitResult r = fit_model(sim.data, mean_var_kernel_options(robot));
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  ASSERT_TRUE(r.model.has_variance());
  ASSERT_FALSE(r.model.target.empty());
  // The kernel part alone (with the model's scalings; a model needs every
  // joint covered) and the mean alone (no target scaling: raw torques).
  Model kernel = mean_var_sub_model(r.model, [](const ModelPart& p) { return !std::holds_alternative<RigidBodyPart>(p); });
  kernel.finalize();
  Model mean = mean_var_sub_model(r.model, [](const ModelPart& p) { return std::holds_alternative<RigidBodyPart>(p); });
  mean.target = TargetScaling();
  mean.finalize();
  const Matrix X = mean_var_data(robot, 30, 38, 0.0, 1.5).data.X;
  const PredictionWithStd both = r.model.predict_with_std(X, Uncertainty::Latent);
  const PredictionWithStd k = kernel.predict_with_std(X, Uncertainty::Latent);
  const PredictionWithStd m = mean.predict_with_std(X, Uncertainty::Latent);
  const PredictionWithStd pred = r.model.predict_with_std(X, Uncertainty::Predictive);
  ASSERT_EQ(both.status, Status::Successful) << both.message;
  for (int j = 0; j < kMeanVarDof; ++j) {
    EXPECT_EQ(r.model.noise_variance()[j], kernel.noise_variance()[j]);
    EXPECT_EQ(r.model.signal_variance()[j], kernel.signal_variance()[j]);
    for (Index i = 0; i < X.rows(); ++i) {
      const double want = k.std(i, j) * k.std(i, j) + m.std(i, j) * m.std(i, j);
      EXPECT_NEAR(both.std(i, j) * both.std(i, j), want, 1e-12 * want);
      EXPECT_NEAR(pred.std(i, j) * pred.std(i, j), want + kernel.noise_variance()[j], 1e-12 * (want + kernel.noise_variance()[j]));
      EXPECT_GT(m.std(i, j), 0.0);
    }
  }
}

// Calibration where the mean's model class is exact: R independent noisy
// training sets (σ = 0.05 N·m) of one robot, test rows from the same state
// distribution. (a) The latent std against the mean's true error
// z = (τ_clean − mean)/std_latent: one training set's errors share one
// parameter error δβ (b ≈ 20 directions), so R = 20 sets give ≈ R·b
// effectively independent values: E z² = 1 within 0.25 (≈ 4 standard errors
// of a mean of ≈ 400 χ²₁ values, sd √(2/400) = 0.07; measured 1.16 here, and
// 1.03 with 100 sets). (b) The predictive
// std against the noisy torques: R·n_t·N = 20·300·3 = 18000 values, almost
// independent (the noise dominates): variance of the standardised residuals
// within 0.06 of 1 (sd √(2/18000) ≈ 0.011, plus σ̂²'s own error: relative sd
// √(2/200) per joint and set, ≈ 0.013 over the 60; measured 1.034, and 1.007
// with 100 sets) and 95 % coverage within 0.01 (binomial sd 0.0016, plus
// σ̂'s error ≈ 0.002; measured 0.946, 0.949 with 100 sets).
TEST(MeanVariance, CalibratedOnDataOfTheExactModelClass) {
  const RobotModel robot = random_robot(kMeanVarDof, 39);
  const double sigma = 0.05;
  const int repeats = 20;
  const Index n_test = 300;
  double z2_latent = 0.0, z2_pred = 0.0, covered = 0.0, count_latent = 0.0, count = 0.0;
  for (int rep = 0; rep < repeats; ++rep) {
    const SimulatedData train = mean_var_data(robot, 200, 100 + rep, sigma);
    const SimulatedData test = mean_var_data(robot, n_test, 500 + rep, sigma);
    const FitResult r = fit_model(train.data, mean_var_options(robot));
    ASSERT_EQ(r.status, Status::Successful) << r.message;
    // The consistent fit keeps the least-squares predictions: Σ_β is exact here.
    EXPECT_EQ(r.mean->identification.fit.outcome, ConsistencyOutcome::Completion);
    const PredictionWithStd latent = r.model.predict_with_std(test.data.X, Uncertainty::Latent);
    const PredictionWithStd pred = r.model.predict_with_std(test.data.X, Uncertainty::Predictive);
    for (Index i = 0; i < n_test; ++i) {
      for (int j = 0; j < kMeanVarDof; ++j) {
        const double zl = (test.clean_tau(i, j) - latent.mean(i, j)) / latent.std(i, j);
        const double zp = (test.data.tau(i, j) - pred.mean(i, j)) / pred.std(i, j);
        z2_latent += zl * zl;
        z2_pred += zp * zp;
        covered += std::abs(zp) <= 1.959963984540054;
        count_latent += 1.0;
        count += 1.0;
      }
    }
  }
  EXPECT_NEAR(z2_latent / count_latent, 1.0, 0.25);
  EXPECT_NEAR(z2_pred / count, 1.0, 0.06);
  EXPECT_NEAR(covered / count, 0.95, 0.01);
}

TEST(MeanVariance, LatentStdGrowsOnFastStates) {
  const RobotModel robot = random_robot(kMeanVarDof, 40);
  const SimulatedData train = mean_var_data(robot, 300, 41, 0.05);
  const FitResult r = fit_model(train.data, mean_var_options(robot));
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  const Matrix slow = mean_var_data(robot, 200, 42, 0.0).data.X;
  const Matrix fast = mean_var_data(robot, 200, 43, 0.0, 3.0).data.X;  // q̇ ×3, q̈ ×9
  const Matrix s = r.model.predict_with_std(slow, Uncertainty::Latent).std;
  const Matrix f = r.model.predict_with_std(fast, Uncertainty::Latent).std;
  for (int j = 0; j < kMeanVarDof; ++j) {
    std::vector<double> a(s.col(j).data(), s.col(j).data() + s.rows()), b(f.col(j).data(), f.col(j).data() + f.rows());
    std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
    std::nth_element(b.begin(), b.begin() + b.size() / 2, b.end());
    // The regressor's rows grow with q̇² and q̈: the latent std by well over 2×.
    EXPECT_GT(b[b.size() / 2], 2.0 * a[a.size() / 2]) << "joint " << j + 1;
  }
}

TEST(MeanVariance, ModelFileKeepsTheVarianceAndFilesWithoutItHaveNone) {
  testing::TempDir dir;
  const RobotModel robot = random_robot(kMeanVarDof, 44);
  const SimulatedData train = mean_var_data(robot, 120, 45, 0.05);
  const Matrix X = mean_var_data(robot, 20, 46, 0.0, 2.0).data.X;
  const FitResult r = fit_model(train.data, mean_var_options(robot));
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  save_model(dir.file("m.dkm"), r.model);
  const Model back = load_model(dir.file("m.dkm"));
  ASSERT_TRUE(back.has_variance());
  EXPECT_TRUE(mean_part(back).covariance == mean_part(r.model).covariance);
  EXPECT_TRUE(back.predict_with_std(X).std == r.model.predict_with_std(X).std);
  EXPECT_TRUE(back.noise_variance() == r.model.noise_variance());

  const FitResult plain = fit_model(train.data, mean_var_options(robot, false));
  ASSERT_EQ(plain.status, Status::Successful) << plain.message;
  EXPECT_FALSE(plain.model.has_variance());
  save_model(dir.file("plain.dkm"), plain.model);
  const Model loaded = load_model(dir.file("plain.dkm"));
  EXPECT_FALSE(loaded.has_variance());
  EXPECT_TRUE(loaded.noise_variance().array().isNaN().all());
  EXPECT_THROW((void)loaded.predict_with_std(X), InvalidArgument);
  EXPECT_TRUE(loaded.predict(X) == r.model.predict(X));

  // A damaged record is refused naming the field.
  for (int damage = 0; damage < 3; ++damage) {
    Model bad = r.model;
    RigidBodyPart& part = std::get<RigidBodyPart>(bad.parts.back());
    if (damage == 0) part.covariance(0, 1) += 1.0;  // asymmetric
    if (damage == 1) part.residual_variance[0] = -1.0;
    if (damage == 2) part.covariance_columns.pop_back();
    try {
      bad.finalize();
      ADD_FAILURE() << "damage " << damage << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(damage == 1 ? "residual_variance" : "covariance"), std::string::npos) << e.what();
    }
  }
}

TEST(MeanVariance, PredictorEqualsTheBatchPath) {
  const RobotModel robot = random_robot(kMeanVarDof, 47);
  const SimulatedData train = mean_var_data(robot, 150, 48, 0.05);
  const Matrix X = mean_var_data(robot, 30, 49, 0.0, 2.0).data.X;
  for (const FitOptions& o : {mean_var_options(robot), mean_var_kernel_options(robot)}) {
    const FitResult r = fit_model(train.data, o);
    ASSERT_EQ(r.status, Status::Successful) << r.message;
    Predictor predictor(r.model);
    ASSERT_TRUE(predictor.has_variance());
    for (Uncertainty kind : {Uncertainty::Latent, Uncertainty::Predictive}) {
      const PredictionWithStd batch = r.model.predict_with_std(X, kind);
      for (Index i = 0; i < X.rows(); ++i) {
        Vector tau(kMeanVarDof), sd(kMeanVarDof);
        const Vector x = X.row(i).transpose();
        ASSERT_EQ(predictor.predict(x.data(), tau.data(), sd.data(), kind), Status::Successful);
        for (int j = 0; j < kMeanVarDof; ++j) {
          EXPECT_NEAR(sd[j], batch.std(i, j), 1e-12 * batch.std(i, j)) << "row " << i << " joint " << j;
          EXPECT_NEAR(tau[j], batch.mean(i, j), 1e-12 * (1.0 + std::abs(batch.mean(i, j))));
        }
      }
    }
  }
}

}  // namespace
}  // namespace dynkern
