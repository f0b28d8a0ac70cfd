#pragma once
/// \file
/// A fitted inverse-dynamics model: everything prediction needs.

#include <string>
#include <string_view>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/types.hpp"
#include "dynkern/model/parts.hpp"
#include "dynkern/model/scaling.hpp"
#include "dynkern/tiles/gram.hpp"

namespace dynkern {

/// Which standard deviation a prediction carries (SPEC §8).
enum class Uncertainty {
  Latent,      ///< of the model's function f(x): √v(x)
  Predictive,  ///< of a new measured torque: √(v(x) + s²λ), the latent plus the noise variance
};

/// "latent" or "predictive".
const char* to_string(Uncertainty kind);
/// Parses "latent" or "predictive"; throws `InvalidArgument` naming the accepted names.
Uncertainty parse_uncertainty(std::string_view name);

/// Predictions with their standard deviations (`Model::predict_with_std`).
struct PredictionWithStd {
  /// `Successful`, or `NumericalIssue` when some latent variance came out
  /// below −1e-12·s²·k(x,x) (a numerical failure, not rounding; its `std`
  /// entry is NaN) or overflowed; `message` names the first such row and joint.
  Status status = Status::NotComputed;
  std::string message;
  Matrix mean;  ///< n × N torques, as `Model::predict`
  Matrix std;   ///< n × N standard deviations in torque units
};

/// A model: input scaling, a list of parts covering each joint exactly once,
/// and target scaling. Immutable after `finalize()`.
///
/// The prediction of joint j is offset_j + scale_j·f_j(x / divisor), f_j the
/// output of the part that covers j (model/parts.hpp for the kinds).
///
/// A robot model maps rows (q, q̇, q̈) of 3N values to N torques. On general
/// data (SPEC §9: rbf on any n × d inputs and k outputs), `inputs` = d and
/// `dof` = k, the number of outputs ("joints" then means outputs).
class Model {
 public:
  int dof = 0;     ///< N joints (general data: k outputs)
  int inputs = 0;  ///< general data: the input width d; 0 = the robot layout (3N)
  std::string solver = "exact";  ///< how the model was fitted ("exact", ...; a record)
  InputScaling input;
  TargetScaling target;
  /// The parts, in fit order; together they cover every joint exactly once.
  std::vector<ModelPart> parts;
  /// Free-form record of how the model was chosen (e.g. cross-validation
  /// results), JSON text; stored in the file, not used for prediction.
  std::string info_json = "{}";

  /// Validates the structure (sizes, joint coverage, finite values) and
  /// prepares the parts (prepared centres, neighbour indices); throws
  /// `InvalidArgument` naming the first problem ("model part 2 …").
  void finalize();

  /// Columns of one input row: 3N, or d on general data.
  Index input_count() const { return inputs > 0 ? inputs : 3 * static_cast<Index>(dof); }

  /// Predicted torques (n × N) for the rows of X (n × `input_count()` raw inputs).
  /// Throws `InvalidArgument` for a wrong column count or a non-finite input
  /// value (naming the row). O(n·m·N + n·D·N), parallel over tiles.
  Matrix predict(const MatrixCRef& X, const TileOptions& tiles = {}) const;
  /// As `predict`, for inputs stored row by row (C order, e.g. a numpy
  /// array): read in place, with the same result bit for bit. (A separate
  /// name: both views accept a plain `Matrix`, so overloads would be ambiguous.)
  Matrix predict_row_major(const RowMatrixCRef& X, const TileOptions& tiles = {}) const;

  /// Whether every part keeps what its predictive variance needs: a finite
  /// s² per joint and the factors (fitted with `SolverOptions::store_variance`
  /// and saved in format ≥ 2). Format-1 files and fits without it: false.
  /// A physics mean (`RigidBodyPart`) needs its parameter covariance Σ_β
  /// (also fitted with `store_variance`).
  bool has_variance() const;
  /// Why `has_variance` is false, one clause for people ("no predictive
  /// variance stored (fitted without SolverOptions::store_variance, ...)";
  /// the physics mean's reason before a kernel part's); empty when true.
  std::string missing_variance() const;

  /// s² of each joint in torque units² (scale_j²·s_j²; SPEC §8: the maximum
  /// likelihood signal variance given λ), NaN where unknown (format-1 files)
  /// and on the joints of a model of the physics mean alone (no prior).
  Vector signal_variance() const;
  /// The noise variance s²λ of each joint in torque units², NaN where unknown.
  /// With a physics mean: the kernel part's s²λ (fitted to the mean's
  /// residual), or on a model of the mean alone the identification's
  /// residual variance σ̂_j² (`Identification::joint_residual_variance`).
  Vector noise_variance() const;

  /// Predictions and their standard deviations for the rows of X (n × `input_count()` raw
  /// inputs): latent √v(x) or predictive √(v(x) + s²λ), in torque units.
  /// With a physics mean, v(x) = the kernel part's + y_j(x)ᵀΣ_β y_j(x)
  /// (the covariance between π and the kernel part is ignored;
  /// docs/uncertainty.md, "The physics mean").
  /// A latent variance in [−1e-12·s²k(x,x), 0) is rounding and becomes 0; one
  /// below is a numerical failure (status, NaN entry). Throws
  /// `InvalidArgument` for the inputs (as `predict`) or when the model has no
  /// variance (`has_variance`). Cost per row on top of `predict`: exact
  /// O(n²) per distinct λ, Nyström O(m²·(1 + L)), random features O(D²·L),
  /// sparse + low-rank O(m² + L·(nnz(L_A) + n·m)), physics mean O(N²·b)
  /// (docs/uncertainty.md).
  PredictionWithStd predict_with_std(const MatrixCRef& X, Uncertainty kind = Uncertainty::Predictive,
                                     const TileOptions& tiles = {}) const;

  /// The parts of one kind, in model order (pointers into `parts`).
  template <class Part>
  std::vector<const Part*> parts_of() const {
    std::vector<const Part*> out;
    for (const ModelPart& p : parts) {
      if (const Part* q = std::get_if<Part>(&p)) out.push_back(q);
    }
    return out;
  }

  /// Number of stored expansion centres over all expansion parts.
  Index centre_count() const;
  /// Number of features over all feature parts.
  Index feature_count() const;
  /// Number of stored training points over all sparse + low-rank parts.
  Index sparse_sample_count() const;
};

}  // namespace dynkern
