#include "dynkern/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "dynkern/core/error.hpp"
#include "model/part_traits.hpp"
#include "model/parts/variance.hpp"

namespace dynkern {

namespace detail {

void check_part_joints(const std::string& where, const std::vector<int>& joints, const std::vector<double>& lambda,
                       int dof) {
  if (joints.empty()) throw_invalid(where + " joints", ">= 1 joint", "none");
  for (int j : joints) {
    if (j < 0 || j >= dof) throw_invalid(where + " joint", "in [0, " + std::to_string(dof) + ")", std::to_string(j));
  }
  if (lambda.size() != joints.size()) {
    throw_invalid(where + " lambda count", std::to_string(joints.size()), std::to_string(lambda.size()));
  }
}

void check_part_kernel(const std::string& where, const Kernel& kernel, PartShape shape) {
  const bool general = kernel.params().inputs > 0;
  if (general != (shape.general_inputs > 0) || kernel.input_count() != shape.inputs() ||
      (!general && kernel.dof() != shape.input_joints())) {
    throw_invalid(where + " kernel", "inputs of " + std::to_string(shape.inputs()) + " columns (N = " + std::to_string(shape.input_joints()) + ")",
                  std::to_string(kernel.input_count()) + " columns (N = " + std::to_string(kernel.dof()) + ")");
  }
}

void scatter_joints(const Matrix& f, const std::vector<int>& joints, MatrixRef out) {
  for (std::size_t c = 0; c < joints.size(); ++c) out.col(joints[c]) = f.col(static_cast<Index>(c));
}

}  // namespace detail

const std::vector<int>& part_joints(const ModelPart& part) {
  return std::visit([](const auto& p) -> const std::vector<int>& { return p.joints; }, part);
}

const std::vector<double>& part_lambda(const ModelPart& part) {
  return std::visit([](const auto& p) -> const std::vector<double>& { return p.lambda; }, part);
}

KernelParams part_kernel(const ModelPart& part) {
  return std::visit(
      [](const auto& p) -> KernelParams {
        using Kind = std::remove_cvref_t<decltype(p)>;
        if constexpr (std::is_same_v<Kind, FeaturePart>) {
          return p.map.kernel;
        } else if constexpr (std::is_same_v<Kind, RigidBodyPart>) {
          throw_invalid("part_kernel: part", "a kernel part", "the rigid-body mean (it has no kernel)");
        } else {
          return p.kernel.params();
        }
      },
      part);
}

const char* part_kind(const ModelPart& part) {
  return detail::visit_part(part, [](const auto&, auto traits) { return decltype(traits)::kind; });
}

void Model::finalize() {
  if (dof < 1) throw_invalid("model dof", ">= 1", std::to_string(dof));
  if (inputs < 0) throw_invalid("model inputs", ">= 0 (0: the robot layout)", std::to_string(inputs));
  const Index d = input_count();
  if (!input.empty() && (input.divisor.size() != d || !(input.divisor.array() > 0.0).all() ||
                         !input.divisor.allFinite())) {
    throw_invalid("model input scaling", std::to_string(d) + " finite divisors > 0",
                  std::to_string(input.divisor.size()) + " values");
  }
  if (!target.empty() && (target.offset.size() != dof || target.scale.size() != dof ||
                          !target.offset.allFinite() || !target.scale.allFinite() ||
                          !(target.scale.array() > 0.0).all())) {
    throw_invalid("model target scaling", std::to_string(dof) + " finite offsets and scales > 0",
                  std::to_string(target.offset.size()) + " offsets, " + std::to_string(target.scale.size()) + " scales");
  }
  if (parts.empty()) throw_invalid("model parts", ">= 1", "0");
  // Every joint: exactly one kernel part, or none where an additive part
  // (the rigid-body mean, at most one) predicts it.
  std::vector<int> covered(static_cast<std::size_t>(dof), 0), added(static_cast<std::size_t>(dof), 0);
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const std::string where = "model part " + std::to_string(p + 1);
    const bool additive = detail::visit_part(parts[p], [&](auto& part, auto traits) {
      decltype(traits)::finalize(part, {dof, inputs, &input, &target}, where);
      return decltype(traits)::additive;
    });
    for (int j : part_joints(parts[p])) ++(additive ? added : covered)[static_cast<std::size_t>(j)];
  }
  for (int j = 0; j < dof; ++j) {
    const int k = covered[static_cast<std::size_t>(j)], a = added[static_cast<std::size_t>(j)];
    if (a > 1 || k > 1 || (k == 0 && a == 0)) {
      throw_invalid("model joint " + std::to_string(j + 1),
                    "predicted by exactly one part besides the rigid-body mean (or by the mean alone)",
                    std::to_string(k) + " kernel parts and " + std::to_string(a) + " rigid-body parts");
    }
  }
}

namespace {

// The inputs every prediction accepts: the model's input columns, finite values (naming the row);
// for either storage order of X.
template <class Inputs>
void check_inputs(const Model& model, const Inputs& X) {
  if (X.cols() != model.input_count()) {
    throw_invalid("input columns",
                  model.inputs > 0 ? std::to_string(model.inputs) + " (the model's inputs)"
                                   : "3N = " + std::to_string(3 * model.dof) + " (the model's N = " +
                                         std::to_string(model.dof) + ")",
                  std::to_string(X.cols()));
  }
  if (!X.allFinite()) {
    for (Index i = 0; i < X.rows(); ++i) {
      if (!X.row(i).allFinite()) throw_invalid("input row " + std::to_string(i + 1), "finite values", "NaN or Inf");
    }
  }
}

// Calls f(part, traits) for every kernel part, then for every additive part
// (the rigid-body mean), which adds to the kernel parts' columns.
template <class F>
void visit_kernel_parts_first(const Model& model, F&& f) {
  for (const bool additive : {false, true}) {
    for (const ModelPart& part : model.parts) {
      detail::visit_part(part, [&](const auto& p, auto traits) {
        if (decltype(traits)::additive == additive) f(p, traits);
      });
    }
  }
}

// The model's standardised predictions of the scaled inputs: kernel parts
// write their joints' columns; additive parts then add to them.
Matrix standardised_mean(const Model& model, const Matrix& scaled, const TileOptions& tiles) {
  Matrix out = Matrix::Zero(scaled.rows(), model.dof);
  visit_kernel_parts_first(model, [&](const auto& p, auto traits) { decltype(traits)::predict(p, scaled, tiles, out); });
  return out;
}

}  // namespace

const char* to_string(Uncertainty kind) { return kind == Uncertainty::Latent ? "latent" : "predictive"; }

Uncertainty parse_uncertainty(std::string_view name) {
  if (name == "latent") return Uncertainty::Latent;
  if (name == "predictive") return Uncertainty::Predictive;
  throw_invalid("uncertainty", "latent or predictive", "'" + std::string(name) + "'");
}

Matrix Model::predict(const MatrixCRef& X, const TileOptions& tiles) const {
  check_inputs(*this, X);
  Matrix out = standardised_mean(*this, input.apply(X), tiles);
  target.restore(out);
  return out;
}

Matrix Model::predict_row_major(const RowMatrixCRef& X, const TileOptions& tiles) const {
  check_inputs(*this, X);
  // The one column-major copy `predict` makes too (InputScaling::apply), divided in place: the same values.
  Matrix scaled = X;
  if (!input.empty()) {
    if (input.divisor.size() != scaled.cols()) {
      throw_invalid("input columns", std::to_string(input.divisor.size()), std::to_string(scaled.cols()));
    }
    scaled.array().rowwise() /= input.divisor.transpose().array();
  }
  Matrix out = standardised_mean(*this, scaled, tiles);
  target.restore(out);
  return out;
}

bool Model::has_variance() const {
  if (parts.empty()) return false;
  for (const ModelPart& part : parts) {
    if (!detail::visit_part(part, [](const auto& p, auto traits) { return decltype(traits)::has_variance(p); })) return false;
  }
  return true;
}

namespace {

// Per joint, in torque units²: s² (noise = false) or s²λ (noise = true) of
// the kernel part covering it; of the additive part (the rigid-body mean:
// its residual variance) only where no kernel part covers the joint.
Vector joint_variance(const Model& model, bool noise) {
  Vector out = Vector::Constant(model.dof, std::nan(""));
  std::vector<bool> covered(static_cast<std::size_t>(model.dof), false);
  visit_kernel_parts_first(model, [&](const auto& p, auto traits) {
    const detail::JointVariances v = decltype(traits)::joint_variances(p);
    for (std::size_t c = 0; c < p.joints.size(); ++c) {
      const auto j = static_cast<std::size_t>(p.joints[c]);
      if (covered[j]) continue;
      out[p.joints[c]] = noise ? v.noise[c] : v.signal[c];
      covered[j] = !decltype(traits)::additive;
    }
  });
  if (!model.target.empty()) out.array() *= model.target.scale.array().square();
  return out;
}

}  // namespace

Vector Model::signal_variance() const { return joint_variance(*this, false); }

Vector Model::noise_variance() const { return joint_variance(*this, true); }

PredictionWithStd Model::predict_with_std(const MatrixCRef& X, Uncertainty kind, const TileOptions& tiles) const {
  check_inputs(*this, X);
  if (!has_variance()) {
    throw_invalid("model variance", "the factors of every part (fit with store_variance, format >= 2)", "none");
  }
  const Matrix scaled = input.apply(X);
  PredictionWithStd out;
  out.mean = standardised_mean(*this, scaled, tiles);
  target.restore(out.mean);
  Matrix latent = Matrix::Zero(X.rows(), dof);
  Matrix prior = Matrix::Zero(X.rows(), dof);
  // Kernel parts write their columns, the rigid-body mean adds its y_jᵀΣ_β y_j.
  visit_kernel_parts_first(
      *this, [&](const auto& p, auto traits) { decltype(traits)::variance(p, scaled, tiles, latent, prior); });
  const Vector noise = noise_variance();  // torque units²
  out.std.resize(X.rows(), dof);
  out.status = Status::Successful;
  for (int j = 0; j < dof; ++j) {
    const double scale2 = target.empty() ? 1.0 : target.scale[j] * target.scale[j];
    for (Index i = 0; i < X.rows(); ++i) {
      double v = latent(i, j);
      if (!detail::clip_latent_variance(v, prior(i, j))) {
        out.std(i, j) = std::nan("");
        if (out.status == Status::Successful) {
          out.status = Status::NumericalIssue;
          out.message = "row " + std::to_string(i + 1) + ", joint " + std::to_string(j + 1) + ": latent variance " +
                        format_value(latent(i, j)) + " below the rounding threshold -1e-12 * s^2 k(x,x) = " +
                        format_value(-1e-12 * prior(i, j)) + " (ill-conditioned factors: increase lambda)";
        }
        continue;
      }
      out.std(i, j) = std::sqrt(scale2 * v + (kind == Uncertainty::Predictive ? noise[j] : 0.0));
    }
  }
  return out;
}

Index Model::centre_count() const {
  Index m = 0;
  for (const ExpansionPart* p : parts_of<ExpansionPart>()) m += p->centres.rows();
  return m;
}

Index Model::feature_count() const {
  Index d = 0;
  for (const FeaturePart* p : parts_of<FeaturePart>()) d += p->map.dimension();
  return d;
}

Index Model::sparse_sample_count() const {
  Index n = 0;
  for (const SparseLowRankPart* p : parts_of<SparseLowRankPart>()) n += p->train.rows();
  return n;
}

}  // namespace dynkern
