#pragma once
/// \file
/// A fitted inverse-dynamics model: everything prediction needs.

#include <string>
#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/model/scaling.hpp"
#include "dynkern/solvers/neighbours.hpp"
#include "dynkern/solvers/random_features.hpp"
#include "dynkern/solvers/sparse_lowrank.hpp"
#include "dynkern/tiles/gram.hpp"

namespace dynkern {

/// One kernel expansion f(x) = Σ_j α_j·k(x, c_j) predicting a group of joints
/// that share a kernel (exact KRR: the centres are the training inputs).
struct ExpansionPart {
  Kernel kernel;
  std::vector<int> joints;     ///< 0-based output joints, ascending
  std::vector<double> lambda;  ///< the ridge λ of each joint (a record)
  Matrix centres;              ///< m × 3N, inputs after the model's input scaling
  Matrix alpha;                ///< m × joints.size()
  PointSet prepared;           ///< kernel.prepare(centres), rebuilt by `Model::finalize`
};

/// A feature-space part f(x) = z(x)ᵀ·W predicting a group of joints that
/// share a kernel (random features, or pol's explicit map).
struct FeaturePart {
  FeatureMap map;              ///< z, with the approximated kernel
  std::vector<int> joints;     ///< 0-based output joints, ascending
  std::vector<double> lambda;  ///< the ridge λ of each joint (a record)
  Matrix weights;              ///< D × joints.size()
};

/// A sparse + low-rank part (solvers/sparse_lowrank.hpp) predicting a group
/// of joints that share a kernel and a taper:
/// f(x) = Σ_c k(x, c)·w_c + Σ_{‖φ(x) − φ(x_j)‖ < r} T(x, x_j)·(k(x, x_j) − k_m(x)ᵀ g_j)·α_j.
struct SparseLowRankPart {
  Kernel kernel;
  std::vector<int> joints;       ///< 0-based output joints, ascending
  std::vector<double> lambda;    ///< the ridge λ of each joint (a record)
  WendlandTaper taper;           ///< radius, d (the kernel's feature width), smoothness
  Matrix centres;                ///< m × 3N, inputs after the model's input scaling
  Matrix centre_weights;         ///< m × joints.size(): w
  Matrix train;                  ///< n × 3N training inputs after the input scaling
  Matrix alpha;                  ///< n × joints.size()
  Matrix residual_basis;         ///< m × n: column j is g_j = (K_mm + εI)⁻¹ k_m(x_j)
  PointSet prepared_centres;     ///< kernel.prepare(centres), rebuilt by `Model::finalize`
  PointSet prepared_train;       ///< kernel.prepare(train), rebuilt by `Model::finalize`
  RadiusNeighbours neighbours;   ///< index over `prepared_train`, rebuilt by `Model::finalize`
};

/// A model: input scaling, a set of parts covering each joint exactly once,
/// and target scaling. Immutable after `finalize()`.
class Model {
 public:
  int dof = 0;
  std::string solver = "exact";  ///< how the model was fitted ("exact", ...)
  InputScaling input;
  TargetScaling target;
  std::vector<ExpansionPart> parts;
  /// Feature-space parts (random features); together with `parts` they
  /// cover every joint exactly once.
  std::vector<FeaturePart> feature_parts;
  /// Sparse + low-rank parts; with the others they cover every joint exactly once.
  std::vector<SparseLowRankPart> sparse_parts;
  /// Free-form record of how the model was chosen (e.g. cross-validation
  /// results), JSON text; stored in the file, not used for prediction.
  std::string info_json = "{}";

  /// Validates the structure (sizes, joint coverage, finite values) and
  /// prepares the centres; throws `InvalidArgument` naming the first problem.
  void finalize();

  /// Predicted torques (n × N) for the rows of X (n × 3N raw inputs).
  /// Throws `InvalidArgument` for a wrong column count or a non-finite input
  /// value (naming the row). O(n·m·N + n·D·N), parallel over tiles.
  Matrix predict(const MatrixCRef& X, const TileOptions& tiles = {}) const;

  /// Number of stored expansion centres over all parts.
  Index centre_count() const;
  /// Number of features over all feature parts.
  Index feature_count() const;
  /// Number of stored training points over all sparse + low-rank parts.
  Index sparse_sample_count() const;
};

}  // namespace dynkern
