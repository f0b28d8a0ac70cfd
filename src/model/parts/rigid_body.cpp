// The rigid-body part τ = Y(q, q̇, q̈)·π (the physics mean): validation,
// batch and real-time prediction by an O(N) RNEA with the lumped parameters
// π plus the friction terms, the predictive variance y_j(x)ᵀΣ_β y_j(x)
// through the regressor row of each joint, the model file.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/symmetric_eigen.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/identification/parameters.hpp"
#include "dynkern/robot/regressor.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot_json.hpp"
#include "model/part_traits.hpp"

namespace dynkern::detail {

namespace {

// The raw (q, q̇, q̈) of a scaled sample into x (3N values).
void raw_sample(const RigidBodyPart& part, const double* scaled, double* x) noexcept {
  const Index d = 3 * static_cast<Index>(part.dynamics.dof());
  if (part.input_divisor.size() == d) {
    for (Index c = 0; c < d; ++c) x[c] = scaled[c] * part.input_divisor[c];
  } else {
    for (Index c = 0; c < d; ++c) x[c] = scaled[c];
  }
}

// One sample: the raw (q, q̇, q̈) from the scaled x, the RNEA with π and the
// friction into tau (N values), then f[j] += tau[j] / scale[j] (the model's
// target scaling is applied after all parts). Allocation-free: `x` and `tau`
// are the caller's buffers of 3N and N values.
void evaluate_sample(const RigidBodyPart& part, RneaWorkspace& ws, const double* scaled, double* x, double* tau,
                     double* f) noexcept {
  const int n = part.dynamics.dof();
  raw_sample(part, scaled, x);
  rnea(part.dynamics, ws, x, x + n, x + 2 * n, tau);
  add_friction_torques(part.dynamics, x + n, tau, part.coulomb_smoothing);
  if (part.target_scale.size() == n) {
    for (int j = 0; j < n; ++j) f[j] += tau[j] / part.target_scale[j];
  } else {
    for (int j = 0; j < n; ++j) f[j] += tau[j];
  }
}

// The buffers of one sample's variance: the raw inputs (3N), the regressor
// block (N × 13N, column-major) and G·y_j (r).
struct RigidBodyVarianceBuffers {
  explicit RigidBodyVarianceBuffers(const RigidBodyPart& part)
      : x(Vector::Zero(3 * part.dynamics.dof())),
        y(Vector::Zero(static_cast<Index>(part.dynamics.dof()) * parameter_count(part.dynamics.dof()))),
        t(Vector::Zero(part.covariance_factor.rows())) {}
  Vector x, y, t;
};

// latent[j] += v_j and prior[j] += v_j for every joint of the scaled sample,
// v_j = ‖G y_j(x)‖² / scale_j² (standardised units; GᵀG = Σ_β, y_j the base
// columns of joint j's regressor row). G y is summed column by column of G
// (contiguous axpys, which vectorise), skipping the zeros of y_j (the links
// before joint j, the other joints' friction). The one formula of the batch
// path and the predictor. Allocation-free; O(N² + N·b·r).
void sample_variance(const RigidBodyPart& part, RneaWorkspace& ws, const double* scaled, RigidBodyVarianceBuffers& buf,
                     double* latent, double* prior) noexcept {
  const int n = part.dynamics.dof();
  raw_sample(part, scaled, buf.x.data());
  RegressorOptions options;
  options.coulomb_smoothing = part.coulomb_smoothing;
  const double* x = buf.x.data();
  regressor(part.dynamics, ws, x, x + n, x + 2 * n, buf.y.data(), n, options);
  const Matrix& g = part.covariance_factor;
  const Index r = g.rows(), b = g.cols();
  double* t = buf.t.data();
  for (int j = 0; j < n; ++j) {
    for (Index k = 0; k < r; ++k) t[k] = 0.0;
    for (Index i = 0; i < b; ++i) {
      const double y = buf.y[part.covariance_columns[static_cast<std::size_t>(i)] * n + j];
      if (y == 0.0) continue;
      const double* gi = g.col(i).data();
      for (Index k = 0; k < r; ++k) t[k] += gi[k] * y;
    }
    double v = 0.0;
    for (Index k = 0; k < r; ++k) v += t[k] * t[k];
    if (part.target_scale.size() == n) v /= part.target_scale[j] * part.target_scale[j];
    latent[j] += v;
    prior[j] += v;
  }
}

class RigidBodyPredictor final : public PredictorPart {
 public:
  RigidBodyPredictor(const RigidBodyPart& part, bool variance)
      : part_(part),
        ws_(part.dynamics),
        x_(Vector::Zero(3 * part.dynamics.dof())),
        tau_(Vector::Zero(part.dynamics.dof())),
        variance_(variance && PartTraits<RigidBodyPart>::has_variance(part)),
        buffers_(part) {
    if (!variance_) {  // drop what only a variance needs
      part_.covariance = part_.covariance_factor = Matrix();
      buffers_.y = buffers_.t = Vector();
    }
  }

  void evaluate(const double* x, double* f) noexcept override { evaluate_sample(part_, ws_, x, x_.data(), tau_.data(), f); }
  bool has_variance() const noexcept override { return variance_; }
  void variance(const double* x, double* latent, double* prior) noexcept override {
    if (variance_) sample_variance(part_, ws_, x, buffers_, latent, prior);
  }

  std::size_t memory_bytes() const noexcept override {
    const auto n = static_cast<std::size_t>(part_.dynamics.dof());
    // π and the workspace's per-link spatial quantities, roughly; the robot's own records besides.
    return (13 * n + 4 * n + 64 * n) * sizeof(double) +
           static_cast<std::size_t>(part_.covariance_factor.size() + buffers_.y.size() + buffers_.t.size()) *
               sizeof(double);
  }

 private:
  RigidBodyPart part_;
  RneaWorkspace ws_;
  Vector x_;
  Vector tau_;
  bool variance_;
  RigidBodyVarianceBuffers buffers_;
};

// The checks of the variance record and G with GᵀG = Σ_β (RigidBodyPart::covariance_factor).
void finalize_covariance(RigidBodyPart& part, const std::string& where) {
  part.covariance_factor = Matrix();
  const std::size_t b = part.covariance_columns.size();
  if (b == 0 && part.covariance.size() == 0 && part.residual_variance.empty()) return;
  const Index p = parameter_count(part.robot.dof());
  if (b == 0 || part.covariance.rows() != static_cast<Index>(b) || part.covariance.cols() != static_cast<Index>(b)) {
    throw_invalid(where + " covariance", "b x b with b = " + std::to_string(b) + " columns (b >= 1)",
                  std::to_string(part.covariance.rows()) + " x " + std::to_string(part.covariance.cols()));
  }
  for (std::size_t i = 0; i < b; ++i) {
    const Index c = part.covariance_columns[i];
    if (c < 0 || c >= p || (i > 0 && c <= part.covariance_columns[i - 1])) {
      throw_invalid(where + " covariance columns", "ascending indices in [0, " + std::to_string(p) + ")",
                    std::to_string(c) + " at position " + std::to_string(i + 1));
    }
  }
  if (part.residual_variance.size() != part.joints.size()) {
    throw_invalid(where + " residual_variance", std::to_string(part.joints.size()) + " values (one per joint)",
                  std::to_string(part.residual_variance.size()));
  }
  for (double v : part.residual_variance) {
    if (!(v >= 0.0) || !std::isfinite(v)) throw_invalid(where + " residual_variance", "finite values >= 0", format_value(v));
  }
  const Matrix& cov = part.covariance;
  if (!cov.allFinite()) throw_invalid(where + " covariance", "finite values", "NaN or Inf");
  const double size = cov.cwiseAbs().maxCoeff();
  if ((cov - cov.transpose()).cwiseAbs().maxCoeff() > 1e-12 * size) {
    throw_invalid(where + " covariance", "a symmetric matrix", "an asymmetric one");
  }
  const SymmetricEigen<Matrix> eig = symmetric_eigen<Matrix>(cov);
  const Vector& values = eig.values;
  if (values.minCoeff() < -1e-9 * std::max(values.maxCoeff(), 0.0)) {
    throw_invalid(where + " covariance", "positive semi-definite", "eigenvalue " + format_value(values.minCoeff()));
  }
  // G = D^(1/2)·Vᵀ over the positive eigenvalues (GᵀG = Σ_β; those ≤ 0 are rounding).
  Index r = 0;
  for (Index k = 0; k < values.size(); ++k) r += values[k] > 0.0;
  part.covariance_factor = Matrix::Zero(r, static_cast<Index>(b));
  for (Index k = values.size() - r, row = 0; k < values.size(); ++k, ++row) {
    part.covariance_factor.row(row) = std::sqrt(values[k]) * eig.vectors.col(k).transpose();
  }
  if (r == 0) part.covariance_factor = Matrix::Zero(1, static_cast<Index>(b));  // Σ_β = 0: v = 0, but stored
}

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
  finalize_covariance(part, where);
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

bool PartTraits<RigidBodyPart>::has_variance(const RigidBodyPart& part) {
  return part.covariance_factor.size() > 0 && part.residual_variance.size() == part.joints.size();
}

std::string PartTraits<RigidBodyPart>::missing_variance(const RigidBodyPart& part) {
  if (has_variance(part)) return {};
  return "no parameter covariance stored for its physics mean (fitted without SolverOptions::store_variance, fit "
         "--mean rbd --store-variance)";
}

JointVariances PartTraits<RigidBodyPart>::joint_variances(const RigidBodyPart& part) {
  // No prior signal variance (the parameters have no prior); the noise is
  // the identification's residual variance, σ̂_j² / scale_j² standardised.
  JointVariances out{std::vector<double>(part.joints.size(), std::nan("")),
                     std::vector<double>(part.joints.size(), std::nan(""))};
  if (part.residual_variance.size() != part.joints.size()) return out;
  for (std::size_t c = 0; c < part.joints.size(); ++c) {
    const int j = part.joints[c];
    const double scale = part.target_scale.size() > j ? part.target_scale[j] : 1.0;
    out.noise[c] = part.residual_variance[c] / (scale * scale);
  }
  return out;
}

void PartTraits<RigidBodyPart>::variance(const RigidBodyPart& part, const MatrixCRef& scaled, const TileOptions&,
                                         MatrixRef latent, MatrixRef prior) {
  const int n = part.dynamics.dof();
  const Index rows = scaled.rows();
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const RowMajor in = scaled;
  RowMajor v = RowMajor::Zero(rows, n), p = RowMajor::Zero(rows, n);
  // Rows are independent: the same values at any thread count, and the
  // predictor's (sample_variance is the one formula).
#pragma omp parallel
  {
    RneaWorkspace ws(part.dynamics);
    RigidBodyVarianceBuffers buffers(part);
#pragma omp for schedule(static)
    for (Index i = 0; i < rows; ++i) sample_variance(part, ws, in.row(i).data(), buffers, v.row(i).data(), p.row(i).data());
  }
  latent += v;
  prior += p;
}

std::unique_ptr<PredictorPart> PartTraits<RigidBodyPart>::predictor(const RigidBodyPart& part, bool variance) {
  return std::make_unique<RigidBodyPredictor>(part, variance);
}

json PartTraits<RigidBodyPart>::write(const RigidBodyPart& part, ArrayWriter& arrays) {
  json out = {{"robot", json::parse(robot_to_json(part.robot))},
          {"terms", part.terms.to_string()},
          {"joints", part.joints},
          {"lambda", part.lambda},
          {"coulomb_smoothing", part.coulomb_smoothing},
          {"parameters", arrays.add(part.parameters)}};
  if (!part.covariance_columns.empty()) {
    std::vector<double> columns(part.covariance_columns.begin(), part.covariance_columns.end());
    out["variance"] = {
        {"columns", arrays.add(Vector(Eigen::Map<const Vector>(columns.data(), static_cast<Index>(columns.size()))))},
        {"covariance", arrays.add(part.covariance)},
        {"residual_variance", arrays.add(Vector(Eigen::Map<const Vector>(part.residual_variance.data(),
                                                                         static_cast<Index>(part.residual_variance.size()))))}};
  }
  return out;
}

namespace {

// The optional "variance" record of a rigid-body part (docs/model-format.md):
// the shapes here, the values in `finalize_covariance`.
void read_covariance(const json& v, const std::string& f, int dof, const ArrayReader& arrays, RigidBodyPart& part) {
  if (!v.is_object()) bad_field(f, "an object", v);
  only_keys(v, f, {"columns", "covariance", "residual_variance"});
  const Matrix columns = arrays.read(member(v, f, "columns"), f + ".columns");
  const Index p = parameter_count(dof);
  if (columns.cols() != 1 || columns.rows() < 1 || columns.rows() > p) {
    throw DataError(f + ".columns: expected a b x 1 array with 1 <= b <= " + std::to_string(p) + ", got " +
                    std::to_string(columns.rows()) + " x " + std::to_string(columns.cols()));
  }
  for (Index i = 0; i < columns.rows(); ++i) {
    const double c = columns(i, 0);
    if (!(c >= 0.0 && c < static_cast<double>(p)) || c != std::floor(c)) {
      throw DataError(f + ".columns: expected integers in [0, " + std::to_string(p) + "), got " + format_value(c));
    }
    part.covariance_columns.push_back(static_cast<Index>(c));
  }
  part.covariance = arrays.read(member(v, f, "covariance"), f + ".covariance");
  const Vector noise = arrays.read_vector(member(v, f, "residual_variance"), f + ".residual_variance", dof);
  part.residual_variance.assign(noise.data(), noise.data() + noise.size());
}

}  // namespace

RigidBodyPart PartTraits<RigidBodyPart>::read(const json& p, const std::string& f, PartShape shape,
                                              const ArrayReader& arrays) {
  only_keys(p, f, {"robot", "terms", "joints", "lambda", "coulomb_smoothing", "parameters", "variance"});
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
  if (p.contains("variance")) read_covariance(p["variance"], f + ".variance", shape.dof, arrays, part);
  return part;
}

}  // namespace dynkern::detail
