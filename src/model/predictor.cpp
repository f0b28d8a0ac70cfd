#include "dynkern/model/predictor.hpp"

#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "model/predictor_parts.hpp"
#include "solvers/feature_row.hpp"

namespace dynkern {

namespace detail {

namespace {

using Vec = xsimd::batch<double>;
constexpr Index kLanes = static_cast<Index>(Vec::size);
// Centres are padded to a multiple of kPad rows, so that every tile consists
// of whole groups of SIMD panels (no partial panel: no packing, no heap
// fallback for wide features) and every dot product of whole vectors.
constexpr Index kPad = 32;
static_assert(kPad % (4 * kLanes) == 0, "the padding must hold whole groups of four vectors");
// Centres per kernel tile: the tile's kernel values (2 KiB) stay in L1 while
// they are dotted with the coefficients, so the kernel row never goes to memory.
constexpr Index kBlock = 256;
static_assert(kBlock % kPad == 0, "blocks must be whole padding units");

Index round_up(Index n, Index m) { return (n + m - 1) / m * m; }

// Σ a[i]·b[i] over len (a multiple of 4·kLanes) values, four vector chains.
double dot(const double* a, const double* b, Index len) {
  Vec s0(0.0), s1(0.0), s2(0.0), s3(0.0);
  for (Index i = 0; i < len; i += 4 * kLanes) {
    s0 = xsimd::fma(Vec::load_unaligned(a + i), Vec::load_unaligned(b + i), s0);
    s1 = xsimd::fma(Vec::load_unaligned(a + i + kLanes), Vec::load_unaligned(b + i + kLanes), s1);
    s2 = xsimd::fma(Vec::load_unaligned(a + i + 2 * kLanes), Vec::load_unaligned(b + i + 2 * kLanes), s2);
    s3 = xsimd::fma(Vec::load_unaligned(a + i + 3 * kLanes), Vec::load_unaligned(b + i + 3 * kLanes), s3);
  }
  alignas(64) double lanes[kLanes];
  ((s0 + s1) + (s2 + s3)).store_aligned(lanes);
  double sum = 0.0;
  for (Index l = 0; l < kLanes; ++l) sum += lanes[l];
  return sum;
}

// f(x) = Σ_j α_j k(x, c_j), block by block of kBlock centres: the kernel's
// vectorised tile of the block against the sample (four SIMD panels per
// column step), then its dot products with the coefficient columns.
class ExpansionPredictor final : public PredictorPart {
 public:
  explicit ExpansionPredictor(const ExpansionPart& part)
      : kernel_(part.kernel), joints_(part.joints) {
    const Index m = part.centres.rows();
    const Index mp = round_up(m, kPad);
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
    row_ = Vector::Zero(kBlock);
    acc_ = Vector::Zero(static_cast<Index>(joints_.size()));
  }

  void evaluate(const double* x, double* f) noexcept override {
    const Index N = kernel_.dof();
    // Features of the sample into its preallocated 1 × d point set (the
    // input is finite and has 3N columns: prepare_into neither throws nor
    // allocates).
    kernel_.prepare_into(Eigen::Map<const Matrix>(x, 1, 3 * N), sample_);
    const Index mp = centres_.size();
    const Index k = alpha_.cols();
    acc_.setZero();
    for (Index i0 = 0; i0 < mp; i0 += kBlock) {
      const Index len = std::min(kBlock, mp - i0);
      kernel_.tile(centres_, i0, i0 + len, sample_, 0, 1, row_.data(), kBlock);
      for (Index c = 0; c < k; ++c) acc_[c] += dot(row_.data(), alpha_.col(c).data() + i0, len);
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
  Vector row_;        // kBlock kernel values
  Vector acc_;        // k sums
};

// f(x) = z(x)ᵀW: the sample's features into preallocated storage, then the
// dot products with the weight columns.
class FeaturePredictor final : public PredictorPart {
 public:
  explicit FeaturePredictor(const FeaturePart& part) : row_(part.map), joints_(part.joints) {
    const Index D = part.weights.rows();
    dp_ = round_up(D, kPad);
    weights_ = Matrix::Zero(dp_, part.weights.cols());
    weights_.topRows(D) = part.weights;
    z_ = Vector::Zero(dp_);  // the padding stays 0
  }

  void evaluate(const double* x, double* f) noexcept override {
    row_.evaluate(x, z_.data());
    for (Index c = 0; c < weights_.cols(); ++c) {
      f[joints_[static_cast<std::size_t>(c)]] += dot(z_.data(), weights_.col(c).data(), dp_);
    }
  }

  Index features() const noexcept override { return row_.dimension(); }
  std::size_t memory_bytes() const noexcept override {
    return row_.memory_bytes() + static_cast<std::size_t>(weights_.size() + z_.size()) * sizeof(double);
  }

 private:
  FeatureRow row_;
  std::vector<int> joints_;
  Index dp_ = 0;
  Matrix weights_;  // dp × k, zero in the padding rows
  Vector z_;        // dp
};

}  // namespace

std::unique_ptr<PredictorPart> make_expansion_predictor(const ExpansionPart& part) {
  return std::make_unique<ExpansionPredictor>(part);
}

std::unique_ptr<PredictorPart> make_feature_predictor(const FeaturePart& part) {
  return std::make_unique<FeaturePredictor>(part);
}

}  // namespace detail

Predictor::Predictor(const Model& model) {
  Model checked = model;
  checked.finalize();  // validates the structure (throws InvalidArgument)
  dof_ = checked.dof;
  divisor_ = checked.input.divisor;
  offset_ = checked.target.offset;
  scale_ = checked.target.scale;
  x_ = Vector::Zero(3 * dof_);
  f_ = Vector::Zero(dof_);
  for (const ExpansionPart& part : checked.parts) parts_.push_back(detail::make_expansion_predictor(part));
  for (const FeaturePart& part : checked.feature_parts) parts_.push_back(detail::make_feature_predictor(part));
  bytes_ = static_cast<std::size_t>(divisor_.size() + offset_.size() + scale_.size() + x_.size() + f_.size()) *
           sizeof(double);
  for (const auto& p : parts_) {
    centres_ += p->centres();
    features_ += p->features();
    bytes_ += p->memory_bytes();
  }
}

Predictor::~Predictor() = default;
Predictor::Predictor(Predictor&&) noexcept = default;
Predictor& Predictor::operator=(Predictor&&) noexcept = default;

Status Predictor::predict(const double* x, double* tau) noexcept {
  if (x == nullptr || tau == nullptr || parts_.empty()) return Status::InvalidInput;
  const Index n = 3 * static_cast<Index>(dof_);
  for (Index c = 0; c < n; ++c) {
    if (!std::isfinite(x[c])) return Status::InvalidInput;
  }
  // The model's input scaling (a division, as InputScaling::apply).
  if (divisor_.size() == n) {
    for (Index c = 0; c < n; ++c) x_[c] = x[c] / divisor_[c];
  } else {
    for (Index c = 0; c < n; ++c) x_[c] = x[c];
  }
  // Scaled inputs can overflow only through a divisor < 1; check again.
  for (Index c = 0; c < n; ++c) {
    if (!std::isfinite(x_[c])) return Status::NumericalIssue;
  }
  f_.setZero();
  for (const auto& part : parts_) part->evaluate(x_.data(), f_.data());
  if (offset_.size() == dof_) {
    for (int j = 0; j < dof_; ++j) f_[j] = f_[j] * scale_[j] + offset_[j];
  }
  for (int j = 0; j < dof_; ++j) {
    if (!std::isfinite(f_[j])) return Status::NumericalIssue;
  }
  for (int j = 0; j < dof_; ++j) tau[j] = f_[j];
  return Status::Successful;
}

Status Predictor::predict(std::span<const double> x, std::span<double> tau) noexcept {
  if (static_cast<Index>(x.size()) != input_size() || static_cast<Index>(tau.size()) != dof_) {
    return Status::InvalidInput;
  }
  return predict(x.data(), tau.data());
}

}  // namespace dynkern
