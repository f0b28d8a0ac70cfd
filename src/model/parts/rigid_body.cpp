// The rigid-body part τ = Y(q, q̇, q̈)·π (the physics mean): validation,
// batch and real-time prediction by an O(N) RNEA with the lumped parameters
// π plus the friction terms, the model file.
#include <cmath>
#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/identification/parameters.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot_json.hpp"
#include "model/part_traits.hpp"

namespace dynkern::detail {

namespace {

// One sample: the raw (q, q̇, q̈) from the scaled x, the RNEA with π and the
// friction into tau (N values), then f[j] += tau[j] / scale[j] (the model's
// target scaling is applied after all parts). Allocation-free: `x` and `tau`
// are the caller's buffers of 3N and N values.
void evaluate_sample(const RigidBodyPart& part, RneaWorkspace& ws, const double* scaled, double* x, double* tau,
                     double* f) noexcept {
  const int n = part.dynamics.dof();
  const Index d = 3 * static_cast<Index>(n);
  if (part.input_divisor.size() == d) {
    for (Index c = 0; c < d; ++c) x[c] = scaled[c] * part.input_divisor[c];
  } else {
    for (Index c = 0; c < d; ++c) x[c] = scaled[c];
  }
  rnea(part.dynamics, ws, x, x + n, x + 2 * n, tau);
  add_friction_torques(part.dynamics, x + n, tau, part.coulomb_smoothing);
  if (part.target_scale.size() == n) {
    for (int j = 0; j < n; ++j) f[j] += tau[j] / part.target_scale[j];
  } else {
    for (int j = 0; j < n; ++j) f[j] += tau[j];
  }
}

class RigidBodyPredictor final : public PredictorPart {
 public:
  explicit RigidBodyPredictor(const RigidBodyPart& part)
      : part_(part), ws_(part.dynamics), x_(Vector::Zero(3 * part.dynamics.dof())), tau_(Vector::Zero(part.dynamics.dof())) {}

  void evaluate(const double* x, double* f) noexcept override { evaluate_sample(part_, ws_, x, x_.data(), tau_.data(), f); }
  // No parameter covariance is stored (PartTraits<RigidBodyPart>::has_variance).
  bool has_variance() const noexcept override { return false; }
  void variance(const double*, double*, double*) noexcept override {}

  std::size_t memory_bytes() const noexcept override {
    const auto n = static_cast<std::size_t>(part_.dynamics.dof());
    // π and the workspace's per-link spatial quantities, roughly; the robot's own records besides.
    return (13 * n + 4 * n + 64 * n) * sizeof(double);
  }

 private:
  RigidBodyPart part_;
  RneaWorkspace ws_;
  Vector x_;
  Vector tau_;
};

}  // namespace

void PartTraits<RigidBodyPart>::finalize(RigidBodyPart& part, PartShape shape, const std::string& where) {
  if (shape.general_inputs > 0) {
    throw_invalid(where + " (rigid-body mean)", "a robot model (q, qd, qdd inputs)",
                  "general data of " + std::to_string(shape.general_inputs) + " inputs");
  }
  const int n = part.robot.dof();
  if (n != shape.dof) {
    throw_invalid(where + " robot", std::to_string(shape.dof) + " joints (the model's N)", std::to_string(n) + " joints");
  }
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) all[static_cast<std::size_t>(j)] = j;
  check_part_joints(where, part.joints, part.lambda, shape.dof);
  if (part.joints != all) throw_invalid(where + " joints", "every joint 1.." + std::to_string(n), "a subset");
  if (part.parameters.size() != parameter_count(n)) {
    throw_invalid(where + " parameters", std::to_string(parameter_count(n)) + " values (13N)",
                  std::to_string(part.parameters.size()));
  }
  if (!part.parameters.allFinite()) throw_invalid(where + " parameters", "finite", "NaN or Inf");
  if (!(part.coulomb_smoothing >= 0.0) || !std::isfinite(part.coulomb_smoothing)) {
    throw_invalid(where + " coulomb_smoothing", "a finite value >= 0", format_value(part.coulomb_smoothing));
  }
  part.dynamics = part.robot.with_parameters(part.parameters);
  part.input_divisor = shape.input != nullptr ? shape.input->divisor : Vector();
  part.target_scale = shape.target != nullptr ? shape.target->scale : Vector();
}

void PartTraits<RigidBodyPart>::predict(const RigidBodyPart& part, const MatrixCRef& scaled, const TileOptions&,
                                        MatrixRef out) {
  const int n = part.dynamics.dof();
  const Index rows = scaled.rows();
  // Row-major copies so that each sample is contiguous; rows are independent
  // (the same result at any thread count).
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> in = scaled;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> f =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(rows, n);
#pragma omp parallel
  {
    RneaWorkspace ws(n);
    Vector x(3 * n), tau(n);
#pragma omp for schedule(static)
    for (Index i = 0; i < rows; ++i) evaluate_sample(part, ws, in.row(i).data(), x.data(), tau.data(), f.row(i).data());
  }
  out += f;
}

JointVariances PartTraits<RigidBodyPart>::joint_variances(const RigidBodyPart& part) {
  const std::vector<double> unknown(part.joints.size(), std::nan(""));
  return {unknown, unknown};
}

std::unique_ptr<PredictorPart> PartTraits<RigidBodyPart>::predictor(const RigidBodyPart& part, bool) {
  return std::make_unique<RigidBodyPredictor>(part);
}

json PartTraits<RigidBodyPart>::write(const RigidBodyPart& part, ArrayWriter& arrays) {
  return {{"robot", json::parse(robot_to_json(part.robot))},
          {"terms", part.terms.to_string()},
          {"joints", part.joints},
          {"lambda", part.lambda},
          {"coulomb_smoothing", part.coulomb_smoothing},
          {"parameters", arrays.add(part.parameters)}};
}

RigidBodyPart PartTraits<RigidBodyPart>::read(const json& p, const std::string& f, PartShape shape,
                                              const ArrayReader& arrays) {
  only_keys(p, f, {"robot", "terms", "joints", "lambda", "coulomb_smoothing", "parameters"});
  RigidBodyPart part;
  const json& robot = member(p, f, "robot");
  if (!robot.is_object()) bad_field(f + ".robot", "a robot description (object)", robot);
  // Their InvalidArgument becomes the reader's "invalid model file (…)".
  part.robot = parse_robot_json(robot.dump(), f + ".robot");
  part.terms = MeanTerms::parse(get_string(member(p, f, "terms"), f + ".terms"), f + ".terms");
  part.joints = get_ints(member(p, f, "joints"), f + ".joints", 0, shape.dof - 1);
  part.lambda = get_numbers(member(p, f, "lambda"), f + ".lambda");
  part.coulomb_smoothing = get_number(member(p, f, "coulomb_smoothing"), f + ".coulomb_smoothing");
  part.parameters = arrays.read_vector(member(p, f, "parameters"), f + ".parameters", parameter_count(shape.dof));
  return part;
}

}  // namespace dynkern::detail
