// The physics mean: π by identification, the kernel parts on its residual
// (back-fitting; then, when asked, the joint solve of joint_mean.cpp), and
// the model that adds both (model/mean.hpp).
#include "dynkern/model/mean.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "dynkern/core/error.hpp"
#include "dynkern/model/fit.hpp"
#include "model/mean_fit.hpp"

namespace dynkern {

const char* to_string(MeanFitting fitting) {
  switch (fitting) {
    case MeanFitting::Backfit:
      return "backfit";
    case MeanFitting::Joint:
      return "joint";
  }
  return "?";
}

MeanFitting parse_mean_fitting(const std::string& name, std::string_view field) {
  if (name == "backfit") return MeanFitting::Backfit;
  if (name == "joint") return MeanFitting::Joint;
  throw_invalid(field, "backfit or joint", "'" + name + "'");
}

MeanFit fit_rigid_body_mean(const Dataset& train, const MeanOptions& options) {
  if (train.general()) {
    throw_invalid("mean", "a robot data set (q, qd, qdd, tau of N joints)", "general data (x1..xd, y1..yk)");
  }
  if (options.robot.dof() != train.dof) {
    throw_invalid("mean robot", std::to_string(train.dof) + " joints (the data's N)",
                  std::to_string(options.robot.dof()) + " joints");
  }
  MeanFit fit;
  IdentifyOptions identify_options = options.identify;
  identify_options.covariance = identify_options.covariance || options.keep_variance;
  fit.identification = identify(options.robot, train, identify_options);
  RigidBodyPart& part = fit.part;
  part.robot = options.robot;
  part.terms = options.identify.terms;
  part.coulomb_smoothing = options.identify.regressor.coulomb_smoothing;
  part.parameters = fit.identification.parameters;
  for (int j = 0; j < train.dof; ++j) {
    part.joints.push_back(j);
    part.lambda.push_back(fit.identification.ridge);
  }
  const Identification& id = fit.identification;
  if (options.keep_variance && id.base_covariance.size() > 0) {
    for (Index k : id.base.independent) part.covariance_columns.push_back(id.columns[static_cast<std::size_t>(k)]);
    part.covariance = id.base_covariance;
    part.residual_variance.assign(id.joint_residual_variance.data(),
                                  id.joint_residual_variance.data() + id.joint_residual_variance.size());
  }
  return fit;
}

Matrix rigid_body_torques(const RigidBodyPart& part, const MatrixCRef& X) {
  Model mean;
  mean.dof = part.robot.dof();
  mean.parts.emplace_back(part);
  mean.finalize();
  return mean.predict(X);
}

std::string describe_mean(const MeanFit& fit) {
  return "rigid-body mean (" + fit.part.terms.to_string() + "): " + describe_identification(fit.identification) +
         ", ridge " + format_value(fit.identification.ridge);
}

namespace detail {

FitResult fit_with_mean(const Dataset& train, const MeanOptions& mean, const SolverOptions& solver,
                        const std::function<FitResult(const Dataset&)>& kernel_fit) {
  MeanOptions options = mean;
  options.keep_variance = options.keep_variance || solver.store_variance;
  const bool joint = kernel_fit && options.fitting == MeanFitting::Joint;
  MeanFit m = fit_rigid_body_mean(train, options);
  FitResult result;
  if (m.identification.status != Status::Successful) {
    result.status = m.identification.status;
    result.message = "rigid-body mean: " + m.identification.message;
    return result;
  }
  if (kernel_fit) {
    Dataset residual = train;
    residual.tau = train.tau - rigid_body_torques(m.part, train.X);
    result = kernel_fit(residual);
    if (result.status != Status::Successful) return result;
    if (joint) {
      result = fit_jointly(train, options, solver, m, result);
      if (result.status != Status::Successful) return result;
      m = std::move(*result.mean);
    }
  } else {
    result.model.dof = train.dof;
    result.model.solver = "none";
    result.status = Status::Successful;
  }
  Model& model = result.model;
  model.parts.emplace_back(m.part);
  model.finalize();
  nlohmann::json info = nlohmann::json::parse(model.info_json.empty() ? "{}" : model.info_json);
  info["mean"] = {{"kind", "rbd"},
                  {"summary", describe_mean(m)},
                  {"terms", m.part.terms.to_string()},
                  {"fitting", to_string(kernel_fit ? options.fitting : MeanFitting::Backfit)},
                  {"residual_rms", std::sqrt(m.identification.fit.residual_sum_of_squares /
                                             static_cast<double>(train.size() * train.dof))}};
  model.info_json = info.dump();
  result.mean = std::move(m);
  return result;
}

void refuse_distributed_mean() {
  throw InvalidArgument("the physics mean (FitOptions::mean, fit --mean rbd) is fitted on one process: its "
                        "identification is not distributed (docs/distributed.md)");
}

}  // namespace detail

}  // namespace dynkern
