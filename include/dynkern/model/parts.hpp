#pragma once
/// \file
/// The kinds of model part: what a fitted model holds for a group of joints.
///
/// A `Model` is a list of `ModelPart`s, a closed `std::variant` of the kinds
/// below. Everything a part kind does — validation, batch prediction, the
/// real-time predictor, the model file — is written once per kind in
/// src/model/parts/<kind>.cpp as a specialisation of the private
/// `PartTraits<Kind>` (src/model/part_traits.hpp) and reached through
/// `std::visit` with no catch-all: a kind missing anywhere fails to compile.
/// docs/design.md ("Models, parts and solvers") has the picture.
///
/// Which solver produces which kind: exact and Nyström KRR → `ExpansionPart`;
/// random features (and pol's explicit map) → `FeaturePart`; sparse +
/// low-rank → `SparseLowRankPart`. A physics mean (`FitOptions::mean`,
/// model/mean.hpp) adds one `RigidBodyPart` on top of them.

#include <string>
#include <variant>
#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/identification/parameters.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/kernels/point_set.hpp"
#include "dynkern/robot/robot.hpp"
#include "dynkern/solvers/neighbours.hpp"
#include "dynkern/solvers/random_features.hpp"
#include "dynkern/solvers/taper.hpp"
#include "dynkern/solvers/variance.hpp"

namespace dynkern {

/// What a part keeps for its predictive variance (SPEC §8; docs/uncertainty.md):
/// the Gaussian-process reading of its fit, prior covariance s²·k̃ and noise
/// variance s²·λ per joint, k̃ the kernel the part's solver worked with.
struct PartVariance {
  /// s² per joint of the part (in the units of the targets the part was fitted
  /// on, i.e. after the model's target scaling), maximum likelihood given λ:
  /// yᵀ(K̃ + λI)⁻¹y / n. NaN where undefined (λ = 0 with a low-rank solver).
  /// Empty: the part has no variance record (a format-1 model file).
  std::vector<double> signal;
  /// The factors v(x) needs (solvers/variance.hpp for their meaning per
  /// solver); empty unless the fit was asked to keep them (`SolverOptions::store_variance`).
  VarianceFactors factors;
};

/// One kernel expansion f(x) = Σ_j α_j·k(x, c_j) predicting a group of joints
/// that share a kernel (exact KRR: the centres are the training inputs).
struct ExpansionPart {
  Kernel kernel;
  std::vector<int> joints;     ///< 0-based output joints, ascending
  std::vector<double> lambda;  ///< the ridge λ of each joint (a record)
  Matrix centres;              ///< m × 3N, inputs after the model's input scaling
  Matrix alpha;                ///< m × joints.size()
  PointSet prepared;           ///< kernel.prepare(centres), rebuilt by `Model::finalize`
  /// Exact: factors of K + λI; Nyström: the DTC factors (solvers/variance.hpp).
  PartVariance variance;
};

/// A feature-space part f(x) = z(x)ᵀ·W predicting a group of joints that
/// share a kernel (random features, or pol's explicit map).
struct FeaturePart {
  FeatureMap map;              ///< z, with the approximated kernel
  std::vector<int> joints;     ///< 0-based output joints, ascending
  std::vector<double> lambda;  ///< the ridge λ of each joint (a record)
  Matrix weights;              ///< D × joints.size()
  /// Bayesian linear regression in feature space: factors of ZᵀZ + λI.
  PartVariance variance;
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
  /// The exact posterior under Q + S: with b = L⁻¹k_m(x), s(x) the tapered
  /// residual kernel row (nonzero at the neighbours only), A = S + λI,
  /// a = b − Lᵀ·G·A⁻¹s(x) (G = `residual_basis`, so Lᵀ·G = Uᵀ) and R·Rᵀ = I + UᵀA⁻¹U,
  /// v(x)/s² = (k(x,x) − ‖b‖²) − s(x)ᵀA⁻¹s(x) + ‖R⁻¹a‖² (docs/uncertainty.md).
  PartVariance variance;
};

/// The physics mean τ = Y(q, q̇, q̈)·π of a robot (docs/identification.md):
/// rigid-body dynamics with the lumped parameters π of its links, and
/// per-joint friction, predicting every joint. It is additive: a model's
/// joint j is Y_j·π plus the kernel part covering j (if any). Evaluated by
/// an O(N) RNEA with π (`RobotModel::with_parameters`), never by the
/// regressor matrix. Only in the robot layout (3N inputs).
struct RigidBodyPart {
  /// The robot's kinematics and gravity (its own mass properties are the
  /// nominal ones, as read from the robot file; the part's dynamics use
  /// `parameters`).
  RobotModel robot;
  MeanTerms terms;             ///< the columns of Y used (a record: the others have π = 0)
  Vector parameters;           ///< π, 13N entries (`RobotModel::parameters` order), 0 off `terms`
  double coulomb_smoothing = 0.0;  ///< ε of the Coulomb column (0: sign(q̇))
  std::vector<int> joints;     ///< every joint 0 … N − 1
  std::vector<double> lambda;  ///< the ridge μ of the fit of π, per joint (a record)
  /// The predictive variance (docs/uncertainty.md, "The physics mean"):
  /// joint j's latent variance at x is y_j(x)ᵀ·covariance·y_j(x), y_j(x) the
  /// entries `covariance_columns` of joint j's regressor row (the base
  /// parameters: Y_B·β = Y·π), and `residual_variance[j]` its noise. All
  /// three empty: none stored (fitted without `SolverOptions::store_variance`).
  std::vector<Index> covariance_columns;  ///< b indices into the 13N layout, ascending
  Matrix covariance;                      ///< Σ_β, b × b symmetric PSD, torque units (`Identification::base_covariance`)
  std::vector<double> residual_variance;  ///< σ̂_j² per joint, torque units² (`Identification::joint_residual_variance`)
  // Rebuilt by `Model::finalize`:
  RobotModel dynamics;         ///< robot.with_parameters(parameters)
  Vector input_divisor;        ///< the model's input scaling (empty: none)
  Vector target_scale;         ///< the model's target scale (empty: none)
  /// G (r × b) with GᵀG = `covariance`: its eigenvectors (rows) times the
  /// square roots of its r positive eigenvalues (those ≤ 0 by rounding
  /// dropped; one zero row when none is positive), so that the variance
  /// ‖G·y‖² is never negative. Empty without a covariance.
  Matrix covariance_factor;
};

/// Any part of a model. Adding a kind: its struct here, one line in this
/// variant, and its `PartTraits` in a new src/model/parts/<kind>.cpp
/// (the compiler then lists every place that needs it).
using ModelPart = std::variant<ExpansionPart, FeaturePart, SparseLowRankPart, RigidBodyPart>;

/// The 0-based joints a part predicts (ascending).
const std::vector<int>& part_joints(const ModelPart& part);
/// The ridge λ of each of the part's joints (a record).
const std::vector<double>& part_lambda(const ModelPart& part);
/// The part's kernel parameters (for a feature part: the approximated
/// kernel). Throws `InvalidArgument` for a `RigidBodyPart` (no kernel).
KernelParams part_kernel(const ModelPart& part);
/// The kind's name as the model file and `describe` spell it: "expansion",
/// "features" or "sparse-lowrank".
const char* part_kind(const ModelPart& part);

}  // namespace dynkern
