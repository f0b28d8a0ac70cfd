// The sparse + low-rank part (solvers/sparse_lowrank.hpp): validation, batch
// and real-time prediction, the model file.
#include <algorithm>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/solvers/sparse_lowrank.hpp"
#include "model/part_traits.hpp"
#include "model/parts/variance.hpp"

namespace dynkern::detail {

namespace {

// One sample's f(x) = Σ_c k(x, c)·w_c + Σ_{‖φ(x) − φ(x_j)‖ < r} T(x, x_j)·(k(x, x_j) − k_m(x)ᵀg_j)·α_j
// with every buffer allocated up front:
// 1. k_m(x) over the padded centres, tile by tile (as the expansion part), and
//    its dot products with the centre weights;
// 2. the neighbours: squared distances to all n training points, one
//    vectorised pass per feature column, as a filter with a relative slack of
//    1e-10; each candidate is confirmed with `squared_distance`, the function
//    the batch path decides membership with, so both find the same set;
// 3. the neighbours' rows gathered into a padded point set, their kernel
//    values in whole tiles, and per neighbour the taper, the residual
//    k(x, x_j) − k_m(x)ᵀg_j (g_j padded with zeros) and the weighted sum.
// Time O(m·d + n·d + s·(m + d)) for s neighbours (s ≤ n: at most O(n·m)).
class SparseLowRankPredictor final : public PredictorPart {
 public:
  SparseLowRankPredictor(const SparseLowRankPart& part, bool variance)
      : kernel_(part.kernel), taper_(part.taper), joints_(part.joints) {
    const PointSet centres = kernel_.prepare(part.centres);
    const PointSet train = kernel_.prepare(part.train);
    const Index m = centres.size();
    const Index n = train.size();
    const Index d = centres.features.cols();
    const Index k = part.alpha.cols();
    mp_ = round_up(m, kPredictorPad);
    const Index np = round_up(n, kPredictorPad);
    centres_.features.resize(mp_, d);
    centres_.features.topRows(m) = centres.features;
    for (Index r = m; r < mp_; ++r) centres_.features.row(r) = centres.features.row(0);
    weights_ = Matrix::Zero(mp_, k);
    weights_.topRows(m) = part.centre_weights;
    basis_ = Matrix::Zero(mp_, n);
    basis_.topRows(m) = part.residual_basis;
    train_ = train;
    alpha_ = part.alpha.transpose();  // k × n: a neighbour's coefficients contiguous
    gathered_.features.resize(np, d);
    for (Index r = 0; r < np; ++r) gathered_.features.row(r) = train.features.row(0);
    sample_.features.resize(1, d);
    kx_ = Vector::Zero(mp_);
    distance_ = Vector::Zero(n);
    found_ = Eigen::Matrix<Index, Eigen::Dynamic, 1>::Zero(n);
    found_distance_ = Vector::Zero(n);
    kv_ = Vector::Zero(np);
    residual_ = Vector::Zero(n);
    acc_ = Vector::Zero(k);
    if (variance) variance_ = PredictorVariance(part.variance, part.joints, part.lambda, mp_);
    if (variance_.available) {
      sparse_ = part.variance.factors.sparse;
      s_ = Vector::Zero(n);
      y_ = Vector::Zero(n);
      z_ = Vector::Zero(n);
      b_ = Vector::Zero(variance_.prior.padded());
      h_ = Vector::Zero(mp_);
      a_ = Vector::Zero(mp_);
    }
  }

  void evaluate(const double* x, double* f) noexcept override {
    const Index k = weights_.cols();
    kernel_row(x);
    for (Index c = 0; c < k; ++c) acc_[c] = simd_dot(kx_.data(), weights_.col(c).data(), mp_);
    const Index count = tapered_residuals();
    for (Index t = 0; t < count; ++t) {
      const Index j = found_[t];
      for (Index c = 0; c < k; ++c) acc_[c] += residual_[t] * alpha_(c, j);
    }
    for (Index c = 0; c < k; ++c) f[joints_[static_cast<std::size_t>(c)]] += acc_[c];
  }

  bool has_variance() const noexcept override { return variance_.available; }

  // v/s² = (k(x,x) − ‖b‖²) − ‖L_A⁻¹P s‖² + ‖R⁻¹(b − Lᵀ·G·A⁻¹s)‖² per λ, with
  // b = L⁻¹k_m(x) and s the tapered residual row (the batch formula,
  // solvers/sparse_lowrank.hpp `sparse_lowrank_variance`). O(m² + L·(nnz(L_A) + n·m)).
  void variance(const double* x, double* latent, double* prior) noexcept override {
    PredictorVariance& v = variance_;
    kernel_row(x);
    const double kxx = kernel_.diagonal(sample_, 0);
    const double low_rank = kxx - v.prior.solve(kx_.data(), b_.data());
    const Index count = tapered_residuals();
    for (Index t = 0; t < count; ++t) s_[found_[t]] = residual_[t];
    const Index n = train_.size();
    for (std::size_t l = 0; l < v.factors.size(); ++l) {
      const SparseFactor& sf = sparse_[l];
      const double sparse = sf.forward_norm2(s_.data(), y_.data());
      sf.backward(y_.data(), z_.data());
      h_.setZero();
      for (Index j = 0; j < n; ++j) {
        const double zj = z_[j];
        const double* g = basis_.col(j).data();
        for (Index r = 0; r < mp_; ++r) h_[r] += zj * g[r];
      }
      v.prior.transpose_times(h_.data(), a_.data());
      for (Index r = 0; r < v.prior.size(); ++r) a_[r] = b_[r] - a_[r];
      v.u[static_cast<Index>(l)] = (low_rank - sparse) + v.factors[l].solve(a_.data(), v.work.data());
    }
    for (Index t = 0; t < count; ++t) s_[found_[t]] = 0.0;
    v.scatter(v.u.data(), kxx, latent, prior);
  }

  Index centres() const noexcept override { return mp_; }
  Index samples() const noexcept override { return train_.size(); }
  std::size_t memory_bytes() const noexcept override {
    return static_cast<std::size_t>(centres_.features.size() + weights_.size() + basis_.size() + train_.features.size() +
                                    alpha_.size() + gathered_.features.size() + sample_.features.size() + kx_.size() +
                                    distance_.size() + found_.size() + found_distance_.size() + kv_.size() +
                                    residual_.size() + acc_.size() + s_.size() + y_.size() + z_.size() + b_.size() +
                                    h_.size() + a_.size()) *
               sizeof(double) +
           variance_.memory_bytes() + factor_bytes();
  }

 private:
  // The training points within the radius, into found_ (ascending) with
  // their squared distances, their feature rows into gathered_; returns the count.
  // The sample's features and k_m(x) over the padded centres into kx_.
  void kernel_row(const double* x) noexcept {
    kernel_.prepare_into(Eigen::Map<const Matrix>(x, 1, kernel_.input_count()), sample_);
    for (Index i0 = 0; i0 < mp_; i0 += kPredictorBlock) {
      const Index len = std::min(kPredictorBlock, mp_ - i0);
      kernel_.tile(centres_, i0, i0 + len, sample_, 0, 1, kx_.data() + i0, len);
    }
  }

  // After kernel_row: the neighbours (found_) and their tapered residuals
  // T(x, x_j)·(k(x, x_j) − k_m(x)ᵀg_j) into residual_; returns their count.
  Index tapered_residuals() noexcept {
    const Index count = find_neighbours();
    const Index padded = round_up(count, kPredictorPad);
    for (Index i0 = 0; i0 < padded; i0 += kPredictorBlock) {
      const Index len = std::min(kPredictorBlock, padded - i0);
      kernel_.tile(gathered_, i0, i0 + len, sample_, 0, 1, kv_.data() + i0, len);
    }
    for (Index t = 0; t < count; ++t) {
      const double r = kv_[t] - simd_dot(kx_.data(), basis_.col(found_[t]).data(), mp_);
      residual_[t] = taper_.of_squared_distance(found_distance_[t]) * r;
    }
    return count;
  }

  std::size_t factor_bytes() const noexcept {
    std::size_t b = 0;
    for (const SparseFactor& f : sparse_) b += (f.perm.size() + f.col_ptr.size() + f.row.size() + f.value.size()) * 8;
    return b;
  }

  Index find_neighbours() noexcept {
    const Index n = train_.size();
    const Index d = train_.features.cols();
    distance_.setZero();
    for (Index c = 0; c < d; ++c) {
      const double s = sample_.features(0, c);
      const double* col = train_.features.col(c).data();
      double* dist = distance_.data();
      for (Index i = 0; i < n; ++i) {
        const double diff = col[i] - s;
        dist[i] += diff * diff;
      }
    }
    const double r2 = taper_.radius * taper_.radius;
    const double filter = r2 * (1.0 + 1e-10);
    Index count = 0;
    for (Index i = 0; i < n; ++i) {
      if (!(distance_[i] < filter)) continue;
      const double exact = squared_distance(sample_, 0, train_, i);
      if (!(exact < r2)) continue;
      found_[count] = i;
      found_distance_[count] = exact;
      gathered_.features.row(count) = train_.features.row(i);
      ++count;
    }
    return count;
  }

  Kernel kernel_;
  WendlandTaper taper_;
  std::vector<int> joints_;
  Index mp_ = 0;
  PointSet centres_;        // mp × d, prepared, padded
  Matrix weights_;          // mp × k, zero in the padding rows
  Matrix basis_;            // mp × n: g_j, zero in the padding rows
  PointSet train_;          // n × d, prepared
  Matrix alpha_;            // k × n
  PointSet gathered_;       // np × d: the neighbours' rows (the rest stale but finite)
  PointSet sample_;         // 1 × d
  Vector kx_;               // mp: k(x, c)
  Vector distance_;         // n: the filter's squared distances
  Eigen::Matrix<Index, Eigen::Dynamic, 1> found_;  // n: neighbour indices
  Vector found_distance_;   // n: their exact squared distances
  Vector kv_;               // np: k(x, x_j) of the neighbours
  Vector residual_;         // n: their tapered residuals
  Vector acc_;              // k sums
  // The variance (when asked for and kept): L, R per λ, the sparse factors, scratch.
  PredictorVariance variance_;
  std::vector<SparseFactor> sparse_;
  Vector s_, y_, z_;        // n: the residual row, L_A⁻¹P s, A⁻¹s
  Vector b_, h_, a_;        // padded m
};

}  // namespace

void PartTraits<SparseLowRankPart>::finalize(SparseLowRankPart& part, PartShape shape, const std::string& where) {
  check_part_kernel(where, part.kernel, shape);
  check_part_joints(where, part.joints, part.lambda, shape.dof);
  part.taper.validate();
  if (part.taper.dimension != static_cast<int>(part.kernel.feature_count())) {
    throw_invalid(where + " taper dimension", std::to_string(part.kernel.feature_count()) + " (the kernel's feature width)",
                  std::to_string(part.taper.dimension));
  }
  const auto k = static_cast<Index>(part.joints.size());
  const Index m = part.centres.rows();
  const Index n = part.train.rows();
  const auto size = [](const Matrix& a) { return std::to_string(a.rows()) + " x " + std::to_string(a.cols()); };
  if (part.centres.cols() != shape.inputs() || m < 1 || part.train.cols() != shape.inputs() || n < 1) {
    throw_invalid(where + " points", "m >= 1 centres and n >= 1 training rows of " + std::to_string(shape.inputs()) + " columns",
                  size(part.centres) + " and " + size(part.train));
  }
  if (part.centre_weights.rows() != m || part.centre_weights.cols() != k || part.alpha.rows() != n ||
      part.alpha.cols() != k || part.residual_basis.rows() != m || part.residual_basis.cols() != n) {
    const std::string mk = std::to_string(m) + " x " + std::to_string(k);
    throw_invalid(where + " coefficients",
                  "weights " + mk + ", alpha " + std::to_string(n) + " x " + std::to_string(k) + ", residual basis " +
                      std::to_string(m) + " x " + std::to_string(n),
                  "weights " + size(part.centre_weights) + ", alpha " + size(part.alpha) + ", residual basis " +
                      size(part.residual_basis));
  }
  if (!part.centres.allFinite() || !part.train.allFinite() || !part.centre_weights.allFinite() ||
      !part.alpha.allFinite() || !part.residual_basis.allFinite()) {
    throw_invalid(where + " values", "finite", "NaN or Inf");
  }
  check_variance(part.variance, part.lambda, {m, true, n}, where);
  part.prepared_centres = part.kernel.prepare(part.centres);
  part.prepared_train = part.kernel.prepare(part.train);
  part.neighbours = RadiusNeighbours(part.prepared_train);
}

void PartTraits<SparseLowRankPart>::predict(const SparseLowRankPart& part, const MatrixCRef& scaled,
                                            const TileOptions& tiles, MatrixRef out) {
  scatter_joints(predict_sparse_lowrank(part.kernel, part.taper, part.prepared_centres, part.centre_weights,
                                        part.prepared_train, part.neighbours, part.alpha, part.residual_basis,
                                        part.kernel.prepare(scaled), tiles),
                 part.joints, out);
}

std::unique_ptr<PredictorPart> PartTraits<SparseLowRankPart>::predictor(const SparseLowRankPart& part, bool variance) {
  return std::make_unique<SparseLowRankPredictor>(part, variance);
}

void PartTraits<SparseLowRankPart>::variance(const SparseLowRankPart& part, const MatrixCRef& scaled,
                                             const TileOptions& tiles, MatrixRef latent, MatrixRef prior) {
  Vector p;
  const Matrix u = sparse_lowrank_variance(part.kernel, part.taper, part.prepared_centres, part.prepared_train,
                                           part.neighbours, part.residual_basis, part.variance.factors,
                                           part.kernel.prepare(scaled), p, tiles);
  scatter_variance(part.variance, part.joints, part.lambda, u, p, 0, latent, prior);
}

json PartTraits<SparseLowRankPart>::write(const SparseLowRankPart& part, ArrayWriter& arrays) {
  return {{"kernel", kernel_to_json(part.kernel.params())},
          {"joints", part.joints},
          {"lambda", part.lambda},
          {"taper",
           {{"function", "wendland"},
            {"radius", part.taper.radius},
            {"dimension", part.taper.dimension},
            {"smoothness", part.taper.smoothness}}},
          {"centres", arrays.add(part.centres)},
          {"centre_weights", arrays.add(part.centre_weights)},
          {"train", arrays.add(part.train)},
          {"alpha", arrays.add(part.alpha)},
          {"residual_basis", arrays.add(part.residual_basis)},
          {"variance", write_variance(part.variance, arrays)}};
}

SparseLowRankPart PartTraits<SparseLowRankPart>::read(const json& p, const std::string& f, PartShape shape,
                                                      const ArrayReader& arrays) {
  only_keys(p, f,
            {"kernel", "joints", "lambda", "taper", "centres", "centre_weights", "train", "alpha", "residual_basis",
             "variance"});
  const json& t = member(p, f, "taper");
  const std::string ft = f + ".taper";
  only_keys(t, ft, {"function", "radius", "dimension", "smoothness"});
  const std::string function = get_string(member(t, ft, "function"), ft + ".function");
  if (function != "wendland") throw DataError(ft + ".function: expected \"wendland\", got \"" + function + "\"");
  WendlandTaper taper;
  taper.radius = get_number(member(t, ft, "radius"), ft + ".radius");
  taper.dimension = static_cast<int>(get_int(member(t, ft, "dimension"), ft + ".dimension", 1, 1 << 20));
  taper.smoothness = static_cast<int>(get_int(member(t, ft, "smoothness"), ft + ".smoothness", 0, 2));
  return SparseLowRankPart{Kernel(kernel_from_json(member(p, f, "kernel"), shape.dof, shape.general_inputs, f + ".kernel")),
                           get_ints(member(p, f, "joints"), f + ".joints", 0, shape.dof - 1),
                           get_numbers(member(p, f, "lambda"), f + ".lambda"),
                           taper,
                           arrays.read(member(p, f, "centres"), f + ".centres"),
                           arrays.read(member(p, f, "centre_weights"), f + ".centre_weights"),
                           arrays.read(member(p, f, "train"), f + ".train"),
                           arrays.read(member(p, f, "alpha"), f + ".alpha"),
                           arrays.read(member(p, f, "residual_basis"), f + ".residual_basis"),
                           {},
                           {},
                           {},
                           p.contains("variance") ? read_variance(p["variance"], f + ".variance", arrays)
                                                  : PartVariance{}};
}

}  // namespace dynkern::detail
