// The kernel-expansion part f(x) = Σ_j α_j k(x, c_j) (exact and Nyström KRR):
// validation, batch and real-time prediction, the model file.
#include <algorithm>
#include <string>

#include "dynkern/core/error.hpp"
#include "model/part_traits.hpp"

namespace dynkern::detail {

namespace {

// f(x) = Σ_j α_j k(x, c_j), block by block of kPredictorBlock centres: the
// kernel's vectorised tile of the block against the sample (four SIMD panels
// per column step), then its dot products with the coefficient columns.
class ExpansionPredictor final : public PredictorPart {
 public:
  explicit ExpansionPredictor(const ExpansionPart& part) : kernel_(part.kernel), joints_(part.joints) {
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

  Index centres() const noexcept override { return centres_.size(); }
  std::size_t memory_bytes() const noexcept override {
    return static_cast<std::size_t>(centres_.features.size() + alpha_.size() + sample_.features.size() +
                                    row_.size() + acc_.size()) *
           sizeof(double);
  }

 private:
  Kernel kernel_;
  std::vector<int> joints_;
  PointSet centres_;  // mp × d, prepared, padded
  Matrix alpha_;      // mp × k, zero in the padding rows
  PointSet sample_;   // 1 × d
  Vector row_;        // kPredictorBlock kernel values
  Vector acc_;        // k sums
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
  part.prepared = part.kernel.prepare(part.centres);
}

void PartTraits<ExpansionPart>::predict(const ExpansionPart& part, const MatrixCRef& scaled, const TileOptions& tiles,
                                        MatrixRef out) {
  const PointSet points = part.kernel.prepare(scaled);
  scatter_joints(gram_times(part.kernel, points, part.prepared, part.alpha, tiles), part.joints, out);
}

std::unique_ptr<PredictorPart> PartTraits<ExpansionPart>::predictor(const ExpansionPart& part) {
  return std::make_unique<ExpansionPredictor>(part);
}

json PartTraits<ExpansionPart>::write(const ExpansionPart& part, ArrayWriter& arrays) {
  return {{"kernel", kernel_to_json(part.kernel.params())},
          {"joints", part.joints},
          {"lambda", part.lambda},
          {"centres", arrays.add(part.centres)},
          {"alpha", arrays.add(part.alpha)}};
}

ExpansionPart PartTraits<ExpansionPart>::read(const json& p, const std::string& f, PartShape shape, const ArrayReader& arrays) {
  only_keys(p, f, {"kernel", "joints", "lambda", "centres", "alpha"});
  return ExpansionPart{Kernel(kernel_from_json(member(p, f, "kernel"), shape.dof, shape.general_inputs, f + ".kernel")),
                       get_ints(member(p, f, "joints"), f + ".joints", 0, shape.dof - 1),
                       get_numbers(member(p, f, "lambda"), f + ".lambda"),
                       arrays.read(member(p, f, "centres"), f + ".centres"),
                       arrays.read(member(p, f, "alpha"), f + ".alpha"),
                       {}};
}

}  // namespace dynkern::detail
