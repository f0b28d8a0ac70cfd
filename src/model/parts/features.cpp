// The feature-space part f(x) = z(x)ᵀW (random features, pol's explicit map):
// validation, batch and real-time prediction, the model file.
#include <algorithm>
#include <string>

#include "dynkern/core/error.hpp"
#include "model/part_traits.hpp"
#include "model/parts/variance.hpp"
#include "solvers/feature_row.hpp"

namespace dynkern::detail {

namespace {

// f(x) = z(x)ᵀW: the sample's features into preallocated storage, then the
// dot products with the weight columns.
class FeaturePredictor final : public PredictorPart {
 public:
  FeaturePredictor(const FeaturePart& part, bool variance) : row_(part.map), joints_(part.joints) {
    const Index D = part.weights.rows();
    dp_ = round_up(D, kPredictorPad);
    weights_ = Matrix::Zero(dp_, part.weights.cols());
    weights_.topRows(D) = part.weights;
    z_ = Vector::Zero(dp_);  // the padding stays 0
    if (variance) variance_ = PredictorVariance(part.variance, part.joints, part.lambda, dp_);
  }

  bool has_variance() const noexcept override { return variance_.available; }

  // λ‖R⁻¹z(x)‖² per λ, prior ‖z(x)‖².
  void variance(const double* x, double* latent, double* prior) noexcept override {
    row_.evaluate(x, z_.data());
    const double zz = simd_dot(z_.data(), z_.data(), dp_);
    PredictorVariance& v = variance_;
    for (std::size_t l = 0; l < v.factors.size(); ++l) {
      v.u[static_cast<Index>(l)] = v.lambdas[l] * v.factors[l].solve(z_.data(), v.work.data());
    }
    v.scatter(v.u.data(), zz, latent, prior);
  }

  void evaluate(const double* x, double* f) noexcept override {
    row_.evaluate(x, z_.data());
    for (Index c = 0; c < weights_.cols(); ++c) {
      f[joints_[static_cast<std::size_t>(c)]] += simd_dot(z_.data(), weights_.col(c).data(), dp_);
    }
  }

  Index features() const noexcept override { return row_.dimension(); }
  std::size_t memory_bytes() const noexcept override {
    return row_.memory_bytes() + static_cast<std::size_t>(weights_.size() + z_.size()) * sizeof(double) +
           variance_.memory_bytes();
  }

 private:
  FeatureRow row_;
  std::vector<int> joints_;
  Index dp_ = 0;
  Matrix weights_;  // dp × k, zero in the padding rows
  Vector z_;        // dp
  PredictorVariance variance_;
};

}  // namespace

void PartTraits<FeaturePart>::finalize(FeaturePart& part, PartShape shape, const std::string& where) {
  part.map.validate();
  check_part_kernel(where, Kernel(part.map.kernel), shape);
  check_part_joints(where, part.joints, part.lambda, shape.dof);
  if (part.weights.rows() != part.map.dimension() || part.weights.cols() != static_cast<Index>(part.joints.size())) {
    throw_invalid(where + " weights", std::to_string(part.map.dimension()) + " x " + std::to_string(part.joints.size()),
                  std::to_string(part.weights.rows()) + " x " + std::to_string(part.weights.cols()));
  }
  if (!part.weights.allFinite()) throw_invalid(where + " weights", "finite", "NaN or Inf");
  check_variance(part.variance, part.lambda, {part.map.dimension(), false, 0}, where);
}

namespace {

// Streams Z = z(X) by blocks of rows, so that Z (n × D) is never held whole:
// consume(first_row, Z_block).
template <class Consume>
void for_each_feature_block(const FeatureMap& map, const MatrixCRef& scaled, Consume&& consume) {
  const Index block = 4096;
  Matrix z;
  for (Index r0 = 0; r0 < scaled.rows(); r0 += block) {
    const Index r = std::min(block, scaled.rows() - r0);
    z.resize(r, map.dimension());
    evaluate_features(map, scaled.middleRows(r0, r), z);
    consume(r0, z);
  }
}

}  // namespace

void PartTraits<FeaturePart>::predict(const FeaturePart& part, const MatrixCRef& scaled, const TileOptions&,
                                      MatrixRef out) {
  for_each_feature_block(part.map, scaled, [&](Index r0, const Matrix& z) {
    const Matrix f = z * part.weights;
    for (std::size_t c = 0; c < part.joints.size(); ++c) {
      out.col(part.joints[c]).segment(r0, z.rows()) = f.col(static_cast<Index>(c));
    }
  });
}

std::unique_ptr<PredictorPart> PartTraits<FeaturePart>::predictor(const FeaturePart& part, bool variance) {
  return std::make_unique<FeaturePredictor>(part, variance);
}

void PartTraits<FeaturePart>::variance(const FeaturePart& part, const MatrixCRef& scaled, const TileOptions&,
                                       MatrixRef latent, MatrixRef prior) {
  for_each_feature_block(part.map, scaled, [&](Index r0, const Matrix& z) {
    feature_variance(part.variance, part.joints, part.lambda, z, r0, latent, prior);
  });
}

json PartTraits<FeaturePart>::write(const FeaturePart& part, ArrayWriter& arrays) {
  const FeatureMap& m = part.map;
  return {{"kernel", kernel_to_json(m.kernel)},
          {"joints", part.joints},
          {"lambda", part.lambda},
          {"map",
           {{"gaussian_frequencies", arrays.add(m.gaussian_frequencies)},
            {"gaussian_scale", m.gaussian_scale},
            {"pol_exact", m.pol_exact},
            {"pol_exact_scale", m.pol_exact_scale},
            {"pol_product_frequencies", arrays.add(m.pol_product_frequencies)},
            {"pol_product_signs", arrays.add(m.pol_product_signs)},
            {"pol_product_scale", m.pol_product_scale},
            {"pol_angle_frequencies", arrays.add(m.pol_angle_frequencies)},
            {"pol_angle_scale", m.pol_angle_scale}}},
          {"weights", arrays.add(part.weights)},
          {"variance", write_variance(part.variance, arrays)}};
}

FeaturePart PartTraits<FeaturePart>::read(const json& p, const std::string& f, PartShape shape, const ArrayReader& arrays) {
  only_keys(p, f, {"kernel", "joints", "lambda", "map", "weights", "variance"});
  FeaturePart part;
  part.map.kernel = kernel_from_json(member(p, f, "kernel"), shape.dof, shape.general_inputs, f + ".kernel");
  const json& m = member(p, f, "map");
  const std::string fm = f + ".map";
  only_keys(m, fm,
            {"gaussian_frequencies", "gaussian_scale", "pol_exact", "pol_exact_scale", "pol_product_frequencies",
             "pol_product_signs", "pol_product_scale", "pol_angle_frequencies", "pol_angle_scale"});
  part.map.gaussian_frequencies = arrays.read(member(m, fm, "gaussian_frequencies"), fm + ".gaussian_frequencies");
  part.map.gaussian_scale = get_number(member(m, fm, "gaussian_scale"), fm + ".gaussian_scale");
  part.map.pol_exact = get_bool(member(m, fm, "pol_exact"), fm + ".pol_exact");
  part.map.pol_exact_scale = get_number(member(m, fm, "pol_exact_scale"), fm + ".pol_exact_scale");
  part.map.pol_product_frequencies =
      arrays.read(member(m, fm, "pol_product_frequencies"), fm + ".pol_product_frequencies");
  part.map.pol_product_signs = arrays.read(member(m, fm, "pol_product_signs"), fm + ".pol_product_signs");
  part.map.pol_product_scale = get_number(member(m, fm, "pol_product_scale"), fm + ".pol_product_scale");
  part.map.pol_angle_frequencies = arrays.read(member(m, fm, "pol_angle_frequencies"), fm + ".pol_angle_frequencies");
  part.map.pol_angle_scale = get_number(member(m, fm, "pol_angle_scale"), fm + ".pol_angle_scale");
  part.joints = get_ints(member(p, f, "joints"), f + ".joints", 0, shape.dof - 1);
  part.lambda = get_numbers(member(p, f, "lambda"), f + ".lambda");
  part.weights = arrays.read(member(p, f, "weights"), f + ".weights");
  if (p.contains("variance")) part.variance = read_variance(p["variance"], f + ".variance", arrays);
  return part;
}

}  // namespace dynkern::detail
