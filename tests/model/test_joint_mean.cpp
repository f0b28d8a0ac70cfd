// The physics mean fitted jointly with the kernel parts (MeanFitting::Joint,
// src/model/joint_mean.cpp), against two independent references:
// - exact KRR: the saddle-point system of the joint objective
//   min Σ_j ‖τ_j − Y_j·π − K·α_j‖² + λ·α_jᵀKα_j, i.e.
//   [K + λI, Y_j; Σ_j Y_jᵀ·, 0]·[α; π] = [τ; 0], solved densely here;
// - every solver: the optimality condition in π, Σ_j Y_jᵀ(τ_j − τ̂_j) = 0
//   (π is unpenalised), which the back-fit does not meet on the same data.
// With store_variance, the covariance of π is the joint model's posterior.
// Data: a 3-DOF random robot with friction plus a term the physics does not
// have (so the kernel has something to learn) and noise.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <memory>
#include <random>
#include <utility>
#include <variant>

#include "dynkern/core/error.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/solver.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/regressor.hpp"
#include "dynkern/tiles/gram.hpp"

namespace {

using dynkern::FitOptions;
using dynkern::Index;
using dynkern::Matrix;
using dynkern::MeanFitting;
using dynkern::Vector;

constexpr int kDof = 3;

const dynkern::RobotModel& robot() {
  static const dynkern::RobotModel r = dynkern::random_robot(kDof, 5);
  return r;
}

// τ of the robot (friction on) + 0.4·sin(2·q1 + j) on joint j + N(0, 0.02²).
dynkern::Dataset data(Index n, std::uint64_t seed) {
  dynkern::SimulationOptions so;
  so.friction = true;
  dynkern::Dataset d = dynkern::simulate(robot(), n, seed, dynkern::joint_sampling(robot()), so).data;
  std::mt19937_64 rng(seed + 1);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (Index s = 0; s < n; ++s) {
    for (int j = 0; j < kDof; ++j) d.tau(s, j) += 0.4 * std::sin(2.0 * d.X(s, 0) + j) + noise(rng);
  }
  return d;
}

// Joint j's regressor rows of every sample: n × p, one matrix per joint.
std::vector<Matrix> regressors(const Matrix& x) {
  dynkern::RneaWorkspace ws(robot());
  const int p = dynkern::parameter_count(kDof);
  std::vector<Matrix> y(kDof, Matrix(x.rows(), p));
  Matrix block(kDof, p);
  for (Index s = 0; s < x.rows(); ++s) {
    const Eigen::RowVectorXd r = x.row(s);
    dynkern::regressor(robot(), ws, r.segment(0, kDof).transpose(), r.segment(kDof, kDof).transpose(),
                       r.segment(2 * kDof, kDof).transpose(), block);
    for (int j = 0; j < kDof; ++j) y[static_cast<std::size_t>(j)].row(s) = block.row(j);
  }
  return y;
}

FitOptions options(MeanFitting fitting, dynkern::SolverKind solver) {
  FitOptions o;
  dynkern::JointSpec spec;
  spec.kernel.type = dynkern::KernelType::Rbf;
  spec.kernel.sigma = 2.0;
  spec.lambda = 1e-2;
  if (solver == dynkern::SolverKind::SparseLowRank) spec.taper_radius = 3.0;
  o.joints = {spec};
  o.solver = solver;
  o.nystrom.rank = 40;
  o.features.features = 200;
  o.sparse.rank = 30;
  o.mean = dynkern::MeanOptions{robot(), {}};
  o.mean->identify.consistency = dynkern::MeanConsistency::None;  // π unconstrained: the references' optimum
  o.mean->fitting = fitting;
  return o;
}

// ‖Σ_j Y_jᵀ(τ_j − τ̂_j)‖ / ‖Σ_j Y_jᵀτ_j‖ on the training set.
double stationarity(const dynkern::Dataset& d, const dynkern::Model& model) {
  const std::vector<Matrix> y = regressors(d.X);
  const Matrix residual = d.tau - model.predict(d.X);
  Vector g = Vector::Zero(y.front().cols()), scale = Vector::Zero(y.front().cols());
  for (int j = 0; j < kDof; ++j) {
    g += y[static_cast<std::size_t>(j)].transpose() * residual.col(j);
    scale += y[static_cast<std::size_t>(j)].transpose() * d.tau.col(j);
  }
  return g.norm() / scale.norm();
}

TEST(JointMean, ExactKrrEqualsTheSaddlePointSolution) {
  const Index n = 90;
  const dynkern::Dataset d = data(n, 11);
  const dynkern::FitResult r = dynkern::fit_model(d, options(MeanFitting::Joint, dynkern::SolverKind::Exact));
  ASSERT_EQ(r.status, dynkern::Status::Successful) << r.message;

  // The reference: one dense system in (α_1..α_N, π), minimum-norm in π
  // (the columns of Y that are not identifiable do not change Y·π).
  const double lambda = 1e-2;
  dynkern::KernelParams kp;
  kp.type = dynkern::KernelType::Rbf;
  kp.dof = kDof;
  kp.sigma = 2.0;
  const dynkern::Kernel kernel(kp);
  const dynkern::PointSet points = kernel.prepare(d.X);
  const Matrix K = dynkern::gram_symmetric(kernel, points);
  const std::vector<Matrix> y = regressors(d.X);
  const Index p = y.front().cols();
  Matrix A = Matrix::Zero(kDof * n + p, kDof * n + p);
  Vector b = Vector::Zero(kDof * n + p);
  for (int j = 0; j < kDof; ++j) {
    A.block(j * n, j * n, n, n) = K + lambda * Matrix::Identity(n, n);
    A.block(j * n, kDof * n, n, p) = y[static_cast<std::size_t>(j)];
    A.block(kDof * n, j * n, p, n) = y[static_cast<std::size_t>(j)].transpose();
    b.segment(j * n, n) = d.tau.col(j);
  }
  const Vector z = A.completeOrthogonalDecomposition().solve(b);
  ASSERT_LT((A * z - b).norm(), 1e-9 * b.norm());
  const Vector pi = z.tail(p);

  const dynkern::Dataset test = data(40, 12);
  const dynkern::PointSet test_points = kernel.prepare(test.X);
  const Matrix Kt = dynkern::gram_cross(kernel, test_points, points);
  const std::vector<Matrix> yt = regressors(test.X);
  Matrix expected(test.X.rows(), kDof);
  for (int j = 0; j < kDof; ++j) {
    expected.col(j) = yt[static_cast<std::size_t>(j)] * pi + Kt * z.segment(j * n, n);
  }
  const Matrix got = r.model.predict(test.X);
  EXPECT_LT((got - expected).norm(), 1e-7 * expected.norm());

  // The back-fit is a different model on these data: the physics first takes
  // all it can, the joint optimum shares the smooth part with the kernel.
  const dynkern::FitResult back = dynkern::fit_model(d, options(MeanFitting::Backfit, dynkern::SolverKind::Exact));
  ASSERT_EQ(back.status, dynkern::Status::Successful) << back.message;
  EXPECT_GT((back.model.predict(test.X) - expected).norm(), 1e-4 * expected.norm());
}

TEST(JointMean, EverySolverMeetsTheOptimalityConditionInPiWhereTheBackfitDoesNot) {
  const dynkern::Dataset d = data(150, 21);
  for (dynkern::SolverKind solver : {dynkern::SolverKind::Exact, dynkern::SolverKind::Nystrom,
                                     dynkern::SolverKind::RandomFeatures, dynkern::SolverKind::SparseLowRank}) {
    SCOPED_TRACE(dynkern::to_string(solver));
    FitOptions o = options(MeanFitting::Joint, solver);
    o.scale_inputs = true;
    o.standardize_targets = true;  // the part's scaling held fixed in the joint solve
    const dynkern::FitResult joint = dynkern::fit_model(d, o);
    ASSERT_EQ(joint.status, dynkern::Status::Successful) << joint.message;
    EXPECT_LT(stationarity(d, joint.model), 1e-8);
    o.mean->fitting = MeanFitting::Backfit;
    const dynkern::FitResult back = dynkern::fit_model(d, o);
    ASSERT_EQ(back.status, dynkern::Status::Successful) << back.message;
    EXPECT_GT(stationarity(d, back.model), 1e-6);
  }
}

// The kernel of o's joint spec fitted to X, and X's prepared points: a part
// problem's first two fields.
struct PreparedKernel {
  dynkern::Kernel kernel;
  dynkern::PointSet points;
};
PreparedKernel prepared_kernel(const FitOptions& o, const Matrix& X) {
  dynkern::KernelParams params = o.joints.front().kernel;
  params.dof = kDof;
  const dynkern::Kernel base(params);
  dynkern::PointSet points = base.prepare(X);
  dynkern::Kernel kernel = base.fitted_to(points);
  return {std::move(kernel), std::move(points)};
}

// The joint solve's W·T (Solver::training_residual): λ·α for the exact and
// sparse + low-rank solvers, against the targets minus the part's own
// predictions at the training inputs (Solver's default, a second algorithm).
TEST(JointMean, TrainingResidualIsTheTargetsMinusTheFitAtTheTrainingInputs) {
  const dynkern::Dataset d = data(120, 23);
  for (dynkern::SolverKind kind : {dynkern::SolverKind::Exact, dynkern::SolverKind::SparseLowRank}) {
    SCOPED_TRACE(dynkern::to_string(kind));
    const FitOptions o = options(MeanFitting::Joint, kind);
    const std::unique_ptr<dynkern::Solver> solver = dynkern::make_solver(o);
    const PreparedKernel k = prepared_kernel(o, d.X);
    const std::vector<int> joints{0, 1, 2};
    const std::vector<double> lambda{1e-2, 1e-3, 1e-1};
    const dynkern::PartProblem problem{k.kernel, k.points, d.X, d.tau, joints, lambda, o.joints.front().taper_radius};
    const dynkern::PartFit fit = solver->fit(problem);
    ASSERT_EQ(fit.status, dynkern::Status::Successful) << fit.message;
    const Matrix own = solver->training_residual(*fit.part, problem);
    const Matrix predicted = solver->Solver::training_residual(*fit.part, problem);
    EXPECT_LT((own - predicted).norm(), 1e-8 * d.tau.norm());
    EXPECT_GT(own.norm(), 1e-3 * d.tau.norm());  // a residual, not zero
    EXPECT_LT(own.norm(), 0.5 * d.tau.norm());   // the kernel explains most of τ
  }
}

// The default for a part whose joints are not 0..k−1 (column c of Y is joint
// joints[c]): one target, joint 2, for the solvers that use the default,
// against Y minus the same part's predictions in a model (Model::predict;
// a second part covers joints 0 and 1).
TEST(JointMean, TrainingResidualOfAPartOnOneLaterJoint) {
  const dynkern::Dataset d = data(120, 29);
  for (dynkern::SolverKind kind : {dynkern::SolverKind::Nystrom, dynkern::SolverKind::RandomFeatures}) {
    SCOPED_TRACE(dynkern::to_string(kind));
    const FitOptions o = options(MeanFitting::Joint, kind);
    const std::unique_ptr<dynkern::Solver> solver = dynkern::make_solver(o);
    const PreparedKernel k = prepared_kernel(o, d.X);
    const std::vector<int> joints{2};
    const std::vector<double> lambda{1e-2};
    const Matrix y = d.tau.col(2);
    const dynkern::PartProblem problem{k.kernel, k.points, d.X, y, joints, lambda, 0.0};
    const dynkern::PartFit fit = solver->fit(problem);
    ASSERT_EQ(fit.status, dynkern::Status::Successful) << fit.message;
    const Matrix own = solver->training_residual(*fit.part, problem);
    ASSERT_EQ(own.rows(), d.X.rows());
    ASSERT_EQ(own.cols(), 1);
    const std::vector<int> others{0, 1};
    const std::vector<double> others_lambda{1e-2, 1e-2};
    const Matrix y01 = d.tau.leftCols(2);
    const dynkern::PartFit rest = solver->fit({k.kernel, k.points, d.X, y01, others, others_lambda, 0.0});
    ASSERT_EQ(rest.status, dynkern::Status::Successful) << rest.message;
    dynkern::Model model;
    model.dof = kDof;
    model.parts = {*rest.part, *fit.part};
    model.finalize();
    const Matrix reference = y - model.predict(d.X).col(2);
    EXPECT_LT((own - reference).norm(), 1e-12 * y.norm());
    EXPECT_GT(own.norm(), 1e-3 * y.norm());
  }
}

TEST(JointMean, NoiseFreePhysicsIsRecoveredExactlyUnderTheDefaultConsistency) {
  dynkern::SimulationOptions so;
  so.friction = true;
  const dynkern::Dataset d = dynkern::simulate(robot(), 150, 31, dynkern::joint_sampling(robot()), so).data;
  FitOptions o = options(MeanFitting::Joint, dynkern::SolverKind::Exact);
  o.mean->identify.consistency = dynkern::MeanConsistency::Physical;
  const dynkern::FitResult r = dynkern::fit_model(d, o);
  ASSERT_EQ(r.status, dynkern::Status::Successful) << r.message;
  dynkern::SimulationOptions fast = so;
  const dynkern::Dataset test = dynkern::simulate(robot(), 60, 32, dynkern::joint_sampling(robot()), fast).data;
  const Matrix got = r.model.predict(test.X);
  EXPECT_LT((got - test.tau).norm(), 1e-8 * test.tau.norm());
}

// With store_variance the mean keeps the posterior covariance of the base
// parameters under the joint model (a GP with explicit basis functions):
// Σ_β = (Σ_j Y_B,jᵀ (s_j²(K + λI))⁻¹ Y_B,j)⁻¹, s_j² = r_jᵀ(K + λI)⁻¹r_j / n of
// the final residual r_j = τ_j − Y_j·π, computed densely here.
TEST(JointMean, StoredCovarianceIsTheJointModelsPosterior) {
  const Index n = 90;
  const double lambda = 1e-2;
  const dynkern::Dataset d = data(n, 41);
  FitOptions o = options(MeanFitting::Joint, dynkern::SolverKind::Exact);
  o.store_variance = true;
  const dynkern::FitResult r = dynkern::fit_model(d, o);
  ASSERT_EQ(r.status, dynkern::Status::Successful) << r.message;
  ASSERT_TRUE(r.model.has_variance());
  EXPECT_EQ(r.model.missing_variance(), "");
  o.store_variance = false;
  const dynkern::FitResult plain = dynkern::fit_model(d, o);
  ASSERT_EQ(plain.status, dynkern::Status::Successful) << plain.message;
  EXPECT_EQ(plain.model.missing_variance().rfind("no parameter covariance stored for its physics mean", 0), 0u)
      << plain.model.missing_variance();
  o.store_variance = true;
  const dynkern::RigidBodyPart* part = nullptr;
  for (const dynkern::ModelPart& p : r.model.parts) {
    if (const auto* rb = std::get_if<dynkern::RigidBodyPart>(&p)) part = rb;
  }
  ASSERT_NE(part, nullptr);
  const Index b = static_cast<Index>(part->covariance_columns.size());
  ASSERT_GT(b, 0);

  dynkern::KernelParams kp;
  kp.type = dynkern::KernelType::Rbf;
  kp.dof = kDof;
  kp.sigma = 2.0;
  const dynkern::Kernel kernel(kp);
  const Matrix K = dynkern::gram_symmetric(kernel, kernel.prepare(d.X));
  const Eigen::LLT<Matrix> A(K + lambda * Matrix::Identity(n, n));
  const std::vector<Matrix> y = regressors(d.X);
  Matrix precision = Matrix::Zero(b, b);
  for (int j = 0; j < kDof; ++j) {
    const Matrix& yj = y[static_cast<std::size_t>(j)];
    const Vector residual = d.tau.col(j) - yj * part->parameters;
    const double s2 = residual.dot(A.solve(residual)) / static_cast<double>(n);
    EXPECT_NEAR(part->residual_variance[static_cast<std::size_t>(j)], s2 * lambda, 1e-8 * s2 * lambda);
    const Matrix yb = yj(Eigen::all, part->covariance_columns);
    precision += yb.transpose() * A.solve(yb) / s2;
  }
  const Matrix expected = precision.ldlt().solve(Matrix::Identity(b, b));
  EXPECT_LT((part->covariance - expected).norm(), 1e-6 * expected.norm());

  // The back-fit keeps the identification's (least-squares) covariance instead.
  o.mean->fitting = MeanFitting::Backfit;
  const dynkern::FitResult back = dynkern::fit_model(d, o);
  ASSERT_EQ(back.status, dynkern::Status::Successful) << back.message;
  ASSERT_TRUE(back.mean.has_value());
  EXPECT_LT((std::get<dynkern::RigidBodyPart>(back.model.parts.back()).covariance - back.mean->identification.base_covariance).norm(),
            1e-12 * back.mean->identification.base_covariance.norm());

  EXPECT_EQ(dynkern::parse_mean_fitting("joint"), MeanFitting::Joint);
  EXPECT_EQ(dynkern::parse_mean_fitting("backfit"), MeanFitting::Backfit);
  EXPECT_THROW((void)dynkern::parse_mean_fitting("both"), dynkern::InvalidArgument);
}

}  // namespace
