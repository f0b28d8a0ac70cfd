// The physics mean's joint solve (model/mean.hpp, `MeanFitting::Joint`):
// π and the kernel parts at the optimum of one objective,
//
//   Σ_j w_j² ( ‖τ_j − Y_j·π − g_j(X)‖² + λ_j·s_j²·‖f_j‖²_H ),   g_j = μ_j + s_j·f_j,
//
// w_j the identification's joint weights, μ_j and s_j the kernel part's
// target scaling (held at the back-fit's) and λ_j, ‖·‖_H the kernel part's
// ridge and norm (its solver's: exact, Nyström, random features or sparse +
// low-rank). For a fixed π the best f_j is the kernel part's own fit to the
// residual, f_j = S_j·r_j with S_j its (symmetric) smoother on the training
// rows; putting it back leaves, in π alone, the generalised least squares
//
//   Σ_j w_j² (τ̃_j − Y_j·π)ᵀ W_j (τ̃_j − Y_j·π),   W_j = I − S_j,  τ̃_j = τ_j − μ_j,
//
// (for exact KRR W_j = λ_j(K_j + λ_j I)⁻¹: the Schur complement of the joint
// normal equations). Its normal equations go to the identification's own
// fit (`refit_identification`: base parameters, physical consistency, the
// prior), so π stays physically consistent; the kernel parts are then fitted
// to τ − Y·π. W_j·Y_j comes from one fit of the kernel part with the columns
// of Y_j as extra targets (same kernel, same λ_j), predicted on the training
// rows. Cost: two more kernel fits per part, the first with
// Σ_j (p_j + 1) targets (p_j: joint j's non-zero regressor columns, ≤ 13N).
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "core/symmetric_eigen.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/identification/identify.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/mean.hpp"
#include "dynkern/model/solver.hpp"
#include "dynkern/robot/regressor.hpp"
#include "model/mean_fit.hpp"
#include "model/part_traits.hpp"

namespace dynkern::detail {

namespace {

// Joint j's regressor over the training rows, restricted to the columns
// (indices into the identification's columns) where it is not zero on them.
struct JointRegressor {
  std::vector<Index> support;
  Matrix y;  // n × support.size()
};

// Calls f(s, block) with the N × p regressor of every training row s.
template <class F>
void for_each_regressor(const RobotModel& robot, const MatrixCRef& x, const RegressorOptions& options, F&& f) {
  const int N = robot.dof();
  RneaWorkspace ws(robot);
  Matrix block(N, parameter_count(N));
  Vector state(3 * N);
  for (Index s = 0; s < x.rows(); ++s) {
    regressor_of_row(robot, ws, x, s, state.data(), block.data(), block.rows(), options);
    f(s, block);
  }
}

// Two passes (the support, then the values): O(n·N·p) memory only for the
// non-zero columns (a serial chain's joint j sees the links from j on).
std::vector<JointRegressor> joint_regressors(const RobotModel& robot, const MatrixCRef& x,
                                             const std::vector<Index>& columns, const RegressorOptions& options) {
  const int N = robot.dof();
  const Index c = static_cast<Index>(columns.size());
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> used = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>::Zero(N, c);
  for_each_regressor(robot, x, options, [&](Index, const Matrix& block) {
    for (Index k = 0; k < c; ++k) used.col(k) = used.col(k) || (block.col(columns[static_cast<std::size_t>(k)]).array() != 0.0);
  });
  std::vector<JointRegressor> out(static_cast<std::size_t>(N));
  for (int j = 0; j < N; ++j) {
    JointRegressor& r = out[static_cast<std::size_t>(j)];
    for (Index k = 0; k < c; ++k) {
      if (used(j, k)) r.support.push_back(k);
    }
    r.y.resize(x.rows(), static_cast<Index>(r.support.size()));
  }
  for_each_regressor(robot, x, options, [&](Index s, const Matrix& block) {
    for (int j = 0; j < N; ++j) {
      JointRegressor& r = out[static_cast<std::size_t>(j)];
      for (std::size_t k = 0; k < r.support.size(); ++k) {
        r.y(s, static_cast<Index>(k)) = block(j, columns[static_cast<std::size_t>(r.support[k])]);
      }
    }
  });
  return out;
}

// The back-fitted model's kernel parts as specs, one per joint (the CV's
// choices when it ran), and which part covers each joint.
struct KernelLayout {
  std::vector<JointSpec> specs;
  std::vector<std::vector<int>> groups;  // joints per kernel part, in model order
};

KernelLayout kernel_layout(const Model& model) {
  KernelLayout layout;
  layout.specs.resize(static_cast<std::size_t>(model.dof));
  for (const ModelPart& part : model.parts) {
    if (std::holds_alternative<RigidBodyPart>(part)) continue;
    const std::vector<int>& joints = part_joints(part);
    const std::vector<double>& lambda = part_lambda(part);
    for (std::size_t c = 0; c < joints.size(); ++c) {
      JointSpec& s = layout.specs[static_cast<std::size_t>(joints[c])];
      s.kernel = part_kernel(part);
      s.lambda = lambda[c];
      if (const auto* sparse = std::get_if<SparseLowRankPart>(&part)) s.taper_radius = sparse->taper.radius;
    }
    layout.groups.push_back(joints);
  }
  return layout;
}

// W·T = (I − S)·T: the kernel part of `spec` fitted to the columns of T
// (λ[c] each) and its residual on the training rows, as its solver computes
// it (`Solver::training_residual`: λ·α where the fit solves (K̃ + λI)·α = T,
// no cancellation when λ is small and S·T ≈ T — a CV on the rounding-level
// residual of noise-free data picks λ at the grid's edge; otherwise T − S·T).
struct Residual {
  Status status = Status::Successful;
  std::string message;
  Matrix values;
};

Residual smoother_residual(const Solver& solver, const JointSpec& spec, const MatrixCRef& X, const MatrixCRef& T,
                           const std::vector<double>& lambda) {
  const Kernel base(spec.kernel);
  const PointSet points = base.prepare(X);
  const Kernel kernel = base.fitted_to(points);
  std::vector<int> columns(static_cast<std::size_t>(T.cols()));
  for (std::size_t c = 0; c < columns.size(); ++c) columns[c] = static_cast<int>(c);
  const PartProblem problem{kernel, points, X, T, columns, lambda, spec.taper_radius, nullptr};
  PartFit fit = solver.fit(problem);
  Residual out;
  if (fit.status != Status::Successful) {
    out.status = fit.status;
    out.message = "the mean's joint solve: " + fit.message;
    return out;
  }
  out.values = solver.training_residual(std::move(*fit.part), problem);
  return out;
}

// The tie-break ε of the generalised least squares: it minimises
// Σ_j r_jᵀ(W_j + εI)r_j, the joint objective plus ε times the physics' own
// residual sum of squares. W_j's eigenvalues lie in [0, 1]; in a direction of
// π the kernel explains to within ε (a noise-free training set, where CV
// picks λ at the grid's edge, and the kernel then reproduces smooth
// regressor columns) the joint objective is flat — there rounding alone
// would decide, and the normal matrix can come out indefinite — and ε gives
// that direction to the physics, as the back-fit does. Elsewhere it moves π
// by a relative ε.
constexpr double kTieBreak = 1e-9;

// The generalised least squares in π (over the identification's columns):
// Σ_j w_j² Y_jᵀW_jY_j, Σ_j w_j² Y_jᵀW_jτ̃_j, Σ_j w_j² τ̃_jᵀW_jτ̃_j.
struct JointProblem {
  Status status = Status::Successful;
  std::string message;
  LeastSquaresProblem problem;
  std::vector<Matrix> joint_gram;  // Y_jᵀW_jY_j per joint, unweighted (the variance's)
};

JointProblem joint_problem(const Solver& solver, const KernelLayout& layout, const Matrix& scaled_x,
                           const Matrix& centred_tau, const std::vector<JointRegressor>& y, const Vector& weights,
                           Index parameters) {
  JointProblem out;
  LeastSquaresProblem& q = out.problem;
  q.gram = Matrix::Zero(parameters, parameters);
  q.rhs = Vector::Zero(parameters);
  q.rows = centred_tau.rows() * centred_tau.cols();
  out.joint_gram.assign(static_cast<std::size_t>(centred_tau.cols()), Matrix::Zero(parameters, parameters));
  for (const std::vector<int>& group : layout.groups) {
    Index width = 0;
    for (int j : group) width += y[static_cast<std::size_t>(j)].y.cols() + 1;
    Matrix T(centred_tau.rows(), width);
    std::vector<double> lambda;
    Index at = 0;
    for (int j : group) {
      const Matrix& yj = y[static_cast<std::size_t>(j)].y;
      T.middleCols(at, yj.cols()) = yj;
      T.col(at + yj.cols()) = centred_tau.col(j);
      lambda.insert(lambda.end(), static_cast<std::size_t>(yj.cols() + 1), layout.specs[static_cast<std::size_t>(j)].lambda);
      at += yj.cols() + 1;
    }
    const Residual w = smoother_residual(solver, layout.specs[static_cast<std::size_t>(group.front())], scaled_x, T, lambda);
    if (w.status != Status::Successful) {
      out.status = w.status;
      out.message = w.message;
      return out;
    }
    const Matrix& W = w.values;  // W_j applied to joint j's columns
    at = 0;
    for (int j : group) {
      const JointRegressor& r = y[static_cast<std::size_t>(j)];
      const Index k = r.y.cols();
      const double w2 = weights.size() > 0 ? weights(j) * weights(j) : 1.0;
      const Matrix g = r.y.transpose() * W.middleCols(at, k);
      Matrix& joint_gram = out.joint_gram[static_cast<std::size_t>(j)];
      joint_gram(r.support, r.support) = 0.5 * (g + g.transpose());
      // W_j + εI in the problem (kTieBreak); the variance's precision is W_j's alone.
      const Vector wt = W.col(at + k) + kTieBreak * centred_tau.col(j);
      q.gram(r.support, r.support) +=
          w2 * (joint_gram(r.support, r.support) + kTieBreak * r.y.transpose() * r.y);
      q.rhs(r.support) += w2 * r.y.transpose() * wt;
      q.target_squares += w2 * centred_tau.col(j).dot(wt);
      at += k + 1;
    }
  }
  return out;
}

// The posterior covariance of the base parameters β under the joint model,
// a Gaussian process with explicit basis functions (Rasmussen & Williams
// 2006, §2.7): f_j ~ GP(0, s_j²·k_j) and noise s_j²λ_j give
//
//   Σ_β = (Σ_j Y_B,jᵀ (s_j²(K_j + λ_jI))⁻¹ Y_B,j)⁻¹ = (Σ_j Y_B,jᵀW_jY_B,j / σ_j²)⁻¹,
//
// σ_j² = s_j²λ_j the fitted kernel part's noise (torque units²), Y_B,j the
// base columns. Stored in the part as the back-fit stores its own Σ_β
// (docs/uncertainty.md, "The physics mean"); the joint weights and a ridge
// are not in it. Fails when the sum is not positive definite.
Status keep_joint_variance(const JointProblem& jp, const Identification& id, const Vector& noise, RigidBodyPart& part,
                           std::string& message) {
  const std::vector<Index>& independent = id.base.independent;
  const Index b = static_cast<Index>(independent.size());
  Matrix precision = Matrix::Zero(b, b);
  for (std::size_t j = 0; j < jp.joint_gram.size(); ++j) {
    precision += jp.joint_gram[j](independent, independent) / noise(static_cast<Index>(j));
  }
  const SymmetricEigen<Matrix> eig = symmetric_eigen<Matrix>(precision);
  const Vector& e = eig.values;
  if (!eig.converged || !e.allFinite() || !(e(0) > 1e-13 * e(b - 1))) {
    message = "the jointly fitted mean's parameter covariance: the precision Σ_j Y_jᵀ(I − S_j)Y_j / σ_j² is singular "
              "(the kernel explains a direction of the physics entirely); fit with the back-fit (--mean-fit backfit)";
    return Status::NotPositiveDefinite;
  }
  part.covariance = eig.vectors * e.cwiseInverse().asDiagonal() * eig.vectors.transpose();
  part.covariance = 0.5 * (part.covariance + part.covariance.transpose()).eval();
  part.covariance_columns.clear();
  for (Index k : independent) part.covariance_columns.push_back(id.columns[static_cast<std::size_t>(k)]);
  part.residual_variance.assign(noise.data(), noise.data() + noise.size());
  return Status::Successful;
}

}  // namespace

FitResult fit_jointly(const Dataset& train, const MeanOptions& mean, const SolverOptions& solver_options,
                      const MeanFit& first, const FitResult& backfit) {
  const Model& fitted = backfit.model;
  const KernelLayout layout = kernel_layout(fitted);
  const std::unique_ptr<Solver> solver = make_solver(solver_options);
  TrainingData data;
  data.dof = train.dof;
  data.input = fitted.input;
  data.target = fitted.target;
  data.X = data.input.apply(train.X);
  Matrix centred = train.tau;
  if (!data.target.empty()) centred.rowwise() -= data.target.offset.transpose();

  const Identification& id = first.identification;
  const std::vector<JointRegressor> y = joint_regressors(mean.robot, train.X, id.columns, mean.identify.regressor);
  const JointProblem jp = joint_problem(*solver, layout, data.X, centred, y, mean.identify.joint_weights,
                                        static_cast<Index>(id.columns.size()));
  FitResult result;
  if (jp.status != Status::Successful) {
    result.status = jp.status;
    result.message = jp.message;
    return result;
  }
  MeanFit joint = first;
  joint.identification = refit_identification(mean.robot, mean.identify, id, jp.problem);
  if (joint.identification.status != Status::Successful) {
    result.status = joint.identification.status;
    result.message = "rigid-body mean (joint solve): " + joint.identification.message;
    return result;
  }
  joint.part.parameters = joint.identification.parameters;
  joint.part.covariance = Matrix();
  joint.part.covariance_columns.clear();
  joint.part.residual_variance.clear();

  data.Y = data.target.standardise(train.tau - rigid_body_torques(joint.part, train.X));
  result = fit_parts(data, layout.specs, *solver);
  if (result.status != Status::Successful) return result;
  if (mean.keep_variance) {
    const Vector noise = result.model.noise_variance();
    if (!noise.allFinite() || !(noise.minCoeff() > 0.0)) {
      result.status = Status::NumericalIssue;
      result.message = "the jointly fitted mean's parameter covariance: a kernel part's noise variance s²λ is not > 0";
      return result;
    }
    result.status = keep_joint_variance(jp, joint.identification, noise, joint.part, result.message);
    if (result.status != Status::Successful) return result;
  }
  result.model.info_json = fitted.info_json;
  result.mean = std::move(joint);
  return result;
}

}  // namespace dynkern::detail
