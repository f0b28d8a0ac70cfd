#pragma once
// What each kind of model part does, written once per kind (private).
//
// `PartTraits<Kind>` is declared here and specialised in the kind's own file
// src/model/parts/<kind>.cpp; there is no primary definition, so a kind of
// `ModelPart` without its traits fails to compile wherever the model visits
// its parts (finalize, predict, the predictor, the file). Every use goes
// through `std::visit` or `for_each_part_kind` with no catch-all.
//
// A specialisation provides:
//   static constexpr const char* kind;      // "expansion", "features", "sparse-lowrank"
//   static constexpr const char* file_key;  // the description's list key ("parts", ...)
//   static constexpr unsigned since_format;  // the first model format version with this kind
//   static constexpr bool additive;         // adds to joints another part covers (the physics mean)
//   static void finalize(Kind&, PartShape shape, const std::string& where);
//       validates sizes and values (throws InvalidArgument naming `where`:
//       joints in [0, dof), one λ each, matrix shapes, finite values)
//       against the model's shape (outputs and input columns)
//       and rebuilds the derived members (prepared points, indices)
//   static void predict(const Kind&, const MatrixCRef& scaled, const TileOptions&, MatrixRef out);
//       writes the part's standardised predictions into its joints' columns
//       of `out` (n × N) for the scaled inputs
//   static std::unique_ptr<PredictorPart> predictor(const Kind&, bool variance);
//       the real-time evaluator (src/model/predictor_parts.hpp), with the
//       copies its variance needs when `variance` and the part has them
//   static json write(const Kind&, ArrayWriter&);
//   static Kind read(const json&, const std::string& field, PartShape shape, const ArrayReader&);
//   static bool has_variance(const Kind&);
//       whether the part keeps what `variance` needs
//   static JointVariances joint_variances(const Kind&);
//       the signal variance s² and the noise variance of each of its joints
//       (standardised units; NaN: unknown)
//   static void variance(const Kind&, const MatrixCRef& scaled, const TileOptions&, MatrixRef latent, MatrixRef prior);
//       writes the latent variance of its joints (standardised units, before
//       the clip at -1e-12·prior) and the prior variance that scales the
//       clip, into its joints' columns (n × N); only when has_variance.
//       A kernel part assigns its columns; an additive part adds to them,
//       and the model calls it after every kernel part (as for predict).
//
// The variance hook of an additive kind (the rigid-body part of issue 14,
// τ = Y(x)·π, parts/rigid_body.cpp): has_variance says whether the parameter
// covariance Σ_β of the base parameters (Y_B·β = Y·π) is stored; variance
// adds y_j(x)ᵀΣ_β y_j(x) / scale_j² per joint to latent and to prior (the
// same value: ‖G·y_j‖² with GᵀG = Σ_β is never negative, nothing to clip);
// joint_variances gives signal NaN (no prior variance) and noise σ̂_j²/scale_j²,
// the identification's residual variance. `Model::noise_variance` takes a
// joint's noise from the kernel part that covers it (the kernel was fitted
// to the mean's residual, so its s²λ is that residual's noise) and from the
// additive part only where no kernel part covers the joint; the latent
// variances add (the cross-covariance of π and the kernel part from the
// back-fitting is ignored). Its predictor's `variance` adds the same for
// one sample; `Predictor` zeroes the sums and builds the kernel parts' evaluators first.
//
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

#include "dynkern/model/parts.hpp"
#include "dynkern/model/scaling.hpp"
#include "dynkern/tiles/gram.hpp"
#include "model/model_io_detail.hpp"
#include "model/predictor_parts.hpp"

namespace dynkern::detail {

/// Per joint of a part (standardised units): the signal variance s² and the
/// noise variance of a measurement (s²λ for the kernel parts); NaN: unknown.
struct JointVariances {
  std::vector<double> signal;
  std::vector<double> noise;
};

template <class Kind>
struct PartTraits;

/// The model's shape a part must fit: `dof` outputs (joints), rows of `inputs` columns.
struct PartShape {
  int dof = 0;             ///< outputs
  int general_inputs = 0;  ///< `Model::inputs`: d on general data, 0 for the robot layout
  const InputScaling* input = nullptr;    ///< the model's scalings (finalize only; null when reading)
  const TargetScaling* target = nullptr;
  /// The N of robot-layout inputs when it differs from the outputs (the
  /// physics mean's joint solve fits a part with more targets than joints,
  /// src/model/joint_mean.cpp); 0: `dof`.
  int input_dof = 0;
  /// N of the inputs' robot layout.
  int input_joints() const { return input_dof > 0 ? input_dof : dof; }
  /// Columns of an input row.
  Index inputs() const { return general_inputs > 0 ? general_inputs : 3 * static_cast<Index>(input_joints()); }
};

/// Whether `v` has a finite s² for every joint and factors for every λ
/// (src/model/parts/variance.cpp).
bool has_variance(const PartVariance& v, const std::vector<double>& lambda);
/// s² and s²·λ per joint (NaN without a record).
JointVariances joint_variances(const PartVariance& v, const std::vector<double>& lambda);

/// `has_variance` and `joint_variances` of the kinds that keep a
/// `PartVariance variance` and a `lambda` per joint (the kernel parts).
template <class Kind>
struct KernelPartVariance {
  static bool has_variance(const Kind& part) { return detail::has_variance(part.variance, part.lambda); }
  static JointVariances joint_variances(const Kind& part) { return detail::joint_variances(part.variance, part.lambda); }
};

template <>
struct PartTraits<ExpansionPart> : KernelPartVariance<ExpansionPart> {
  static constexpr const char* kind = "expansion";
  static constexpr unsigned since_format = 1;
  static constexpr bool additive = false;
  static constexpr const char* file_key = "parts";
  static void finalize(ExpansionPart& part, PartShape shape, const std::string& where);
  static void predict(const ExpansionPart& part, const MatrixCRef& scaled, const TileOptions& tiles, MatrixRef out);
  static std::unique_ptr<PredictorPart> predictor(const ExpansionPart& part, bool variance);
  static json write(const ExpansionPart& part, ArrayWriter& arrays);
  static ExpansionPart read(const json& p, const std::string& field, PartShape shape, const ArrayReader& arrays);
  static void variance(const ExpansionPart& part, const MatrixCRef& scaled, const TileOptions& tiles, MatrixRef latent,
                       MatrixRef prior);
};

template <>
struct PartTraits<FeaturePart> : KernelPartVariance<FeaturePart> {
  static constexpr const char* kind = "features";
  static constexpr unsigned since_format = 1;
  static constexpr bool additive = false;
  static constexpr const char* file_key = "feature_parts";
  static void finalize(FeaturePart& part, PartShape shape, const std::string& where);
  static void predict(const FeaturePart& part, const MatrixCRef& scaled, const TileOptions& tiles, MatrixRef out);
  static std::unique_ptr<PredictorPart> predictor(const FeaturePart& part, bool variance);
  static json write(const FeaturePart& part, ArrayWriter& arrays);
  static FeaturePart read(const json& p, const std::string& field, PartShape shape, const ArrayReader& arrays);
  static void variance(const FeaturePart& part, const MatrixCRef& scaled, const TileOptions& tiles, MatrixRef latent,
                       MatrixRef prior);
};

template <>
struct PartTraits<SparseLowRankPart> : KernelPartVariance<SparseLowRankPart> {
  static constexpr const char* kind = "sparse-lowrank";
  static constexpr unsigned since_format = 1;
  static constexpr bool additive = false;
  static constexpr const char* file_key = "sparse_parts";
  static void finalize(SparseLowRankPart& part, PartShape shape, const std::string& where);
  static void predict(const SparseLowRankPart& part, const MatrixCRef& scaled, const TileOptions& tiles, MatrixRef out);
  static std::unique_ptr<PredictorPart> predictor(const SparseLowRankPart& part, bool variance);
  static json write(const SparseLowRankPart& part, ArrayWriter& arrays);
  static SparseLowRankPart read(const json& p, const std::string& field, PartShape shape, const ArrayReader& arrays);
  static void variance(const SparseLowRankPart& part, const MatrixCRef& scaled, const TileOptions& tiles, MatrixRef latent,
                       MatrixRef prior);
};

template <>
struct PartTraits<RigidBodyPart> {
  static constexpr const char* kind = "rigid-body";
  static constexpr const char* file_key = "rigid_body_parts";
  static constexpr unsigned since_format = 2;
  static constexpr bool additive = true;
  static void finalize(RigidBodyPart& part, PartShape shape, const std::string& where);
  static void predict(const RigidBodyPart& part, const MatrixCRef& scaled, const TileOptions& tiles, MatrixRef out);
  static std::unique_ptr<PredictorPart> predictor(const RigidBodyPart& part, bool variance);
  // Whether Σ_β (its factor) and the residual variances are stored.
  static bool has_variance(const RigidBodyPart& part);
  // signal NaN (no prior), noise σ̂_j² / scale_j².
  static JointVariances joint_variances(const RigidBodyPart& part);
  // Adds (+=, after the kernel parts) y_j(x)ᵀΣ_β y_j(x) / scale_j² to latent and prior.
  static void variance(const RigidBodyPart& part, const MatrixCRef& scaled, const TileOptions& tiles, MatrixRef latent,
                       MatrixRef prior);
  static json write(const RigidBodyPart& part, ArrayWriter& arrays);
  static RigidBodyPart read(const json& p, const std::string& field, PartShape shape, const ArrayReader& arrays);
};

/// Calls f(part, traits) with the concrete part and its `PartTraits` (no catch-all).
template <class Part, class F>
decltype(auto) visit_part(Part&& part, F&& f) {
  return std::visit(
      [&](auto& concrete) -> decltype(auto) {
        using Kind = std::remove_cvref_t<decltype(concrete)>;
        return f(concrete, PartTraits<Kind>{});
      },
      std::forward<Part>(part));
}

/// Calls f(std::type_identity<Kind>{}) for every kind of `ModelPart`, in variant order.
template <class F>
void for_each_part_kind(F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (f(std::type_identity<std::variant_alternative_t<I, ModelPart>>{}), ...);
  }(std::make_index_sequence<std::variant_size_v<ModelPart>>{});
}

/// The checks every kind makes of its joint list and λ record: joints
/// ascending in [0, dof), at least one, one λ per joint.
void check_part_joints(const std::string& where, const std::vector<int>& joints, const std::vector<double>& lambda,
                       int dof);
/// A part's kernel takes the model's inputs (and, in the robot layout, its N).
void check_part_kernel(const std::string& where, const Kernel& kernel, PartShape shape);

/// Scatters the columns of f (n × joints.size()) into out's joint columns.
void scatter_joints(const Matrix& f, const std::vector<int>& joints, MatrixRef out);

}  // namespace dynkern::detail
