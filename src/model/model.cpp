#include "dynkern/model/model.hpp"

#include <algorithm>
#include <string>

#include "dynkern/core/error.hpp"

namespace dynkern {

namespace {

// A part's joint list (non-empty, each in [0, dof), counted in `covered`) and
// one λ per joint; the same rules for every part type.
void check_joints(const std::string& where, const std::vector<int>& joints, const std::vector<double>& lambda, int dof,
                  std::vector<int>& covered) {
  if (joints.empty()) throw_invalid(where + " joints", ">= 1 joint", "none");
  for (int j : joints) {
    if (j < 0 || j >= dof) throw_invalid(where + " joint", "in [0, " + std::to_string(dof) + ")", std::to_string(j));
    ++covered[static_cast<std::size_t>(j)];
  }
  if (lambda.size() != joints.size()) {
    throw_invalid(where + " lambda count", std::to_string(joints.size()), std::to_string(lambda.size()));
  }
}

}  // namespace

void Model::finalize() {
  if (dof < 1) throw_invalid("model dof", ">= 1", std::to_string(dof));
  if (!input.empty() && (input.divisor.size() != 3 * dof || !(input.divisor.array() > 0.0).all() ||
                         !input.divisor.allFinite())) {
    throw_invalid("model input scaling", std::to_string(3 * dof) + " finite divisors > 0",
                  std::to_string(input.divisor.size()) + " values");
  }
  if (!target.empty() && (target.offset.size() != dof || target.scale.size() != dof ||
                          !target.offset.allFinite() || !target.scale.allFinite() ||
                          !(target.scale.array() > 0.0).all())) {
    throw_invalid("model target scaling", std::to_string(dof) + " finite offsets and scales > 0",
                  std::to_string(target.offset.size()) + " offsets, " + std::to_string(target.scale.size()) + " scales");
  }
  if (parts.empty() && feature_parts.empty() && sparse_parts.empty()) throw_invalid("model parts", ">= 1", "0");
  std::vector<int> covered(static_cast<std::size_t>(dof), 0);
  for (std::size_t p = 0; p < parts.size(); ++p) {
    ExpansionPart& part = parts[p];
    const std::string where = "model part " + std::to_string(p + 1);
    if (part.kernel.dof() != dof) throw_invalid(where + " kernel dof", std::to_string(dof), std::to_string(part.kernel.dof()));
    check_joints(where, part.joints, part.lambda, dof, covered);
    if (part.centres.cols() != 3 * dof || part.centres.rows() < 1) {
      throw_invalid(where + " centres", "m >= 1 rows of " + std::to_string(3 * dof) + " columns",
                    std::to_string(part.centres.rows()) + " x " + std::to_string(part.centres.cols()));
    }
    if (part.alpha.rows() != part.centres.rows() || part.alpha.cols() != static_cast<Index>(part.joints.size())) {
      throw_invalid(where + " coefficients",
                    std::to_string(part.centres.rows()) + " x " + std::to_string(part.joints.size()),
                    std::to_string(part.alpha.rows()) + " x " + std::to_string(part.alpha.cols()));
    }
    if (!part.centres.allFinite() || !part.alpha.allFinite()) throw_invalid(where + " values", "finite", "NaN or Inf");
    part.prepared = part.kernel.prepare(part.centres);
  }
  for (std::size_t p = 0; p < feature_parts.size(); ++p) {
    FeaturePart& part = feature_parts[p];
    const std::string where = "model feature part " + std::to_string(p + 1);
    if (part.map.kernel.dof != dof) {
      throw_invalid(where + " kernel dof", std::to_string(dof), std::to_string(part.map.kernel.dof));
    }
    part.map.validate();
    check_joints(where, part.joints, part.lambda, dof, covered);
    if (part.weights.rows() != part.map.dimension() || part.weights.cols() != static_cast<Index>(part.joints.size())) {
      throw_invalid(where + " weights", std::to_string(part.map.dimension()) + " x " + std::to_string(part.joints.size()),
                    std::to_string(part.weights.rows()) + " x " + std::to_string(part.weights.cols()));
    }
    if (!part.weights.allFinite()) throw_invalid(where + " weights", "finite", "NaN or Inf");
  }
  for (std::size_t p = 0; p < sparse_parts.size(); ++p) {
    SparseLowRankPart& part = sparse_parts[p];
    const std::string where = "model sparse part " + std::to_string(p + 1);
    if (part.kernel.dof() != dof) throw_invalid(where + " kernel dof", std::to_string(dof), std::to_string(part.kernel.dof()));
    check_joints(where, part.joints, part.lambda, dof, covered);
    part.taper.validate();
    if (part.taper.dimension != static_cast<int>(part.kernel.feature_count())) {
      throw_invalid(where + " taper dimension", std::to_string(part.kernel.feature_count()) + " (the kernel's feature width)",
                    std::to_string(part.taper.dimension));
    }
    const auto k = static_cast<Index>(part.joints.size());
    const Index m = part.centres.rows();
    const Index n = part.train.rows();
    if (part.centres.cols() != 3 * dof || m < 1 || part.train.cols() != 3 * dof || n < 1) {
      throw_invalid(where + " points", "m >= 1 centres and n >= 1 training rows of " + std::to_string(3 * dof) + " columns",
                    std::to_string(m) + " x " + std::to_string(part.centres.cols()) + " and " + std::to_string(n) + " x " +
                        std::to_string(part.train.cols()));
    }
    if (part.centre_weights.rows() != m || part.centre_weights.cols() != k || part.alpha.rows() != n ||
        part.alpha.cols() != k || part.residual_basis.rows() != m || part.residual_basis.cols() != n) {
      throw_invalid(where + " coefficients",
                    "weights " + std::to_string(m) + " x " + std::to_string(k) + ", alpha " + std::to_string(n) + " x " +
                        std::to_string(k) + ", residual basis " + std::to_string(m) + " x " + std::to_string(n),
                    "weights " + std::to_string(part.centre_weights.rows()) + " x " + std::to_string(part.centre_weights.cols()) +
                        ", alpha " + std::to_string(part.alpha.rows()) + " x " + std::to_string(part.alpha.cols()) +
                        ", residual basis " + std::to_string(part.residual_basis.rows()) + " x " +
                        std::to_string(part.residual_basis.cols()));
    }
    if (!part.centres.allFinite() || !part.train.allFinite() || !part.centre_weights.allFinite() ||
        !part.alpha.allFinite() || !part.residual_basis.allFinite()) {
      throw_invalid(where + " values", "finite", "NaN or Inf");
    }
    part.prepared_centres = part.kernel.prepare(part.centres);
    part.prepared_train = part.kernel.prepare(part.train);
    part.neighbours = RadiusNeighbours(part.prepared_train);
  }
  for (int j = 0; j < dof; ++j) {
    if (covered[static_cast<std::size_t>(j)] != 1) {
      throw_invalid("model joint " + std::to_string(j + 1), "predicted by exactly one part",
                    std::to_string(covered[static_cast<std::size_t>(j)]) + " parts");
    }
  }
}

Matrix Model::predict(const MatrixCRef& X, const TileOptions& tiles) const {
  if (X.cols() != 3 * dof) {
    throw_invalid("input columns", "3N = " + std::to_string(3 * dof) + " (the model's N = " + std::to_string(dof) + ")",
                  std::to_string(X.cols()));
  }
  if (!X.allFinite()) {
    for (Index i = 0; i < X.rows(); ++i) {
      if (!X.row(i).allFinite()) throw_invalid("input row " + std::to_string(i + 1), "finite values", "NaN or Inf");
    }
  }
  const Matrix scaled = input.apply(X);
  Matrix out(X.rows(), dof);
  for (const ExpansionPart& part : parts) {
    const PointSet points = part.kernel.prepare(scaled);
    const Matrix f = gram_times(part.kernel, points, part.prepared, part.alpha, tiles);
    for (std::size_t c = 0; c < part.joints.size(); ++c) out.col(part.joints[c]) = f.col(static_cast<Index>(c));
  }
  for (const FeaturePart& part : feature_parts) {
    // Streamed by blocks of rows so that Z (n × D) is never held whole.
    const Index block = 4096;
    Matrix z;
    for (Index r0 = 0; r0 < scaled.rows(); r0 += block) {
      const Index r = std::min(block, scaled.rows() - r0);
      z.resize(r, part.map.dimension());
      evaluate_features(part.map, scaled.middleRows(r0, r), z);
      const Matrix f = z * part.weights;
      for (std::size_t c = 0; c < part.joints.size(); ++c) {
        out.col(part.joints[c]).segment(r0, r) = f.col(static_cast<Index>(c));
      }
    }
  }
  for (const SparseLowRankPart& part : sparse_parts) {
    const Matrix f = predict_sparse_lowrank(part.kernel, part.taper, part.prepared_centres, part.centre_weights,
                                            part.prepared_train, part.neighbours, part.alpha, part.residual_basis,
                                            part.kernel.prepare(scaled), tiles);
    for (std::size_t c = 0; c < part.joints.size(); ++c) out.col(part.joints[c]) = f.col(static_cast<Index>(c));
  }
  target.restore(out);
  return out;
}

Index Model::sparse_sample_count() const {
  Index n = 0;
  for (const SparseLowRankPart& part : sparse_parts) n += part.train.rows();
  return n;
}

Index Model::feature_count() const {
  Index d = 0;
  for (const FeaturePart& part : feature_parts) d += part.map.dimension();
  return d;
}

Index Model::centre_count() const {
  Index m = 0;
  for (const ExpansionPart& part : parts) m += part.centres.rows();
  return m;
}

}  // namespace dynkern
