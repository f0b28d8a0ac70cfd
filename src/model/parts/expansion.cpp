// The kernel-expansion part f(x) = Σ_j α_j k(x, c_j) (exact and Nyström KRR):
// validation, batch and real-time prediction, the model file.
#include <algorithm>
#include <string>

#include "dynkern/core/error.hpp"
#include "model/part_traits.hpp"
#include "model/parts/variance.hpp"

namespace dynkern::detail {

namespace {

// f(x) = Σ_j α_j k(x, c_j), block by block of kPredictorBlock centres: the
// kernel's vectorised tile of the block against the sample (four SIMD panels
// per column step), then its dot products with the coefficient columns.
class ExpansionPredictor final : public PredictorPart {
 public:
  ExpansionPredictor(const ExpansionPart& part, bool variance) : kernel_(part.kernel), joints_(part.joints) {
    const Index m = part.centres.rows();
    const Index mp = round_up(m, kPredictorPad);
    const PointSet prepared = kernel_.prepare(part.centres);
    const Index d = prepared.features.cols();
    // Padding rows: copies of the first centre with zero coefficients (their
    // kernel values are ordinary numbers; they add exact zeros).
    centres_.features.resize(mp, d);
    centres_.features.topRows(m) = prepared.features;
    for (Index r = m; r < mp; ++r) centres_.features.row(r) = prepared.features.row(0);
    alpha_ = Matrix::Zero(mp, part.alpha.cols());
    alpha_.topRows(m) = part.alpha;
    sample_.features.resize(1, d);
    row_ = Vector::Zero(kPredictorBlock);
    acc_ = Vector::Zero(static_cast<Index>(joints_.size()));
    if (variance) {
      variance_ = PredictorVariance(part.variance, part.joints, part.lambda, mp);
      if (variance_.available) kc_ = Vector::Zero(mp);
    }
  }

  void evaluate(const double* x, double* f) noexcept override {
    // Features of the sample into its preallocated 1 × d point set (the
    // input is finite and has the kernel's columns: prepare_into neither
    // throws nor allocates).
    kernel_.prepare_into(Eigen::Map<const Matrix>(x, 1, kernel_.input_count()), sample_);
    const Index mp = centres_.size();
    const Index k = alpha_.cols();
    acc_.setZero();
    for (Index i0 = 0; i0 < mp; i0 += kPredictorBlock) {
      const Index len = std::min(kPredictorBlock, mp - i0);
      kernel_.tile(centres_, i0, i0 + len, sample_, 0, 1, row_.data(), kPredictorBlock);
      for (Index c = 0; c < k; ++c) acc_[c] += simd_dot(row_.data(), alpha_.col(c).data() + i0, len);
    }
    for (Index c = 0; c < k; ++c) f[joints_[static_cast<std::size_t>(c)]] += acc_[c];
  }

  bool has_variance() const noexcept override { return variance_.available; }

  // The whole kernel row k_c(x) (m values; the padding's are not used), then
  // exact: k(x,x) − ‖F⁻¹k_c‖² per λ; DTC: b = L⁻¹k_c, k(x,x) − ‖b‖² + λ‖R⁻¹b‖².
  void variance(const double* x, double* latent, double* prior) noexcept override {
    kernel_.prepare_into(Eigen::Map<const Matrix>(x, 1, kernel_.input_count()), sample_);
    const Index mp = centres_.size();
    for (Index i0 = 0; i0 < mp; i0 += kPredictorBlock) {
      const Index len = std::min(kPredictorBlock, mp - i0);
      kernel_.tile(centres_, i0, i0 + len, sample_, 0, 1, kc_.data() + i0, len);
    }
    const double kxx = kernel_.diagonal(sample_, 0);
    PredictorVariance& v = variance_;
    if (v.prior.size() == 0) {
      for (std::size_t l = 0; l < v.factors.size(); ++l) v.u[static_cast<Index>(l)] = kxx - v.factors[l].solve(kc_.data(), v.work.data());
    } else {
      const double residual = kxx - v.prior.solve(kc_.data(), v.work.data());
      for (std::size_t l = 0; l < v.factors.size(); ++l) {
        v.u[static_cast<Index>(l)] = residual + v.lambdas[l] * v.factors[l].solve(v.work.data(), v.work2.data());
      }
    }
    v.scatter(v.u.data(), kxx, latent, prior);
  }

  Index centres() const noexcept override { return centres_.size(); }
  std::size_t memory_bytes() const noexcept override {
    return static_cast<std::size_t>(centres_.features.size() + alpha_.size() + sample_.features.size() +
                                    row_.size() + acc_.size() + kc_.size()) *
               sizeof(double) +
           variance_.memory_bytes();
  }

 private:
  Kernel kernel_;
  std::vector<int> joints_;
  PointSet centres_;  // mp × d, prepared, padded
  Matrix alpha_;      // mp × k, zero in the padding rows
  PointSet sample_;   // 1 × d
  Vector row_;        // kPredictorBlock kernel values
  Vector acc_;        // k sums
  PredictorVariance variance_;  // the factors (when asked for and kept)
  Vector kc_;         // mp kernel values (variance only)
};

}  // namespace

void PartTraits<ExpansionPart>::finalize(ExpansionPart& part, PartShape shape, const std::string& where) {
  check_part_kernel(where, part.kernel, shape);
  check_part_joints(where, part.joints, part.lambda, shape.dof);
  if (part.centres.cols() != shape.inputs() || part.centres.rows() < 1) {
    throw_invalid(where + " centres", "m >= 1 rows of " + std::to_string(shape.inputs()) + " columns",
                  std::to_string(part.centres.rows()) + " x " + std::to_string(part.centres.cols()));
  }
  if (part.alpha.rows() != part.centres.rows() || part.alpha.cols() != static_cast<Index>(part.joints.size())) {
    throw_invalid(where + " coefficients", std::to_string(part.centres.rows()) + " x " + std::to_string(part.joints.size()),
                  std::to_string(part.alpha.rows()) + " x " + std::to_string(part.alpha.cols()));
  }
  if (!part.centres.allFinite() || !part.alpha.allFinite()) throw_invalid(where + " values", "finite", "NaN or Inf");
  check_variance(part.variance, part.lambda, {part.centres.rows(), part.variance.factors.prior.size() > 0, 0}, where);
  part.prepared = part.kernel.prepare(part.centres);
}

void PartTraits<ExpansionPart>::predict(const ExpansionPart& part, const MatrixCRef& scaled, const TileOptions& tiles,
                                        MatrixRef out) {
  const PointSet points = part.kernel.prepare(scaled);
  scatter_joints(gram_times(part.kernel, points, part.prepared, part.alpha, tiles), part.joints, out);
}

std::unique_ptr<PredictorPart> PartTraits<ExpansionPart>::predictor(const ExpansionPart& part, bool variance) {
  return std::make_unique<ExpansionPredictor>(part, variance);
}

void PartTraits<ExpansionPart>::variance(const ExpansionPart& part, const MatrixCRef& scaled, const TileOptions& tiles,
                                         MatrixRef latent, MatrixRef prior) {
  expansion_variance(part.kernel, part.prepared, part.variance, part.joints, part.lambda, part.kernel.prepare(scaled),
                     tiles, latent, prior);
}

json PartTraits<ExpansionPart>::write(const ExpansionPart& part, ArrayWriter& arrays) {
  return {{"kernel", kernel_to_json(part.kernel.params())},
          {"joints", part.joints},
          {"lambda", part.lambda},
          {"centres", arrays.add(part.centres)},
          {"alpha", arrays.add(part.alpha)},
          {"variance", write_variance(part.variance, arrays)}};
}

ExpansionPart PartTraits<ExpansionPart>::read(const json& p, const std::string& f, PartShape shape, const ArrayReader& arrays) {
  only_keys(p, f, {"kernel", "joints", "lambda", "centres", "alpha", "variance"});
  return ExpansionPart{Kernel(kernel_from_json(member(p, f, "kernel"), shape.dof, shape.general_inputs, f + ".kernel")),
                       get_ints(member(p, f, "joints"), f + ".joints", 0, shape.dof - 1),
                       get_numbers(member(p, f, "lambda"), f + ".lambda"),
                       arrays.read(member(p, f, "centres"), f + ".centres"),
                       arrays.read(member(p, f, "alpha"), f + ".alpha"),
                       {},
                       p.contains("variance") ? read_variance(p["variance"], f + ".variance", arrays) : PartVariance{}};
}

}  // namespace dynkern::detail
