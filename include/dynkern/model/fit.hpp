#pragma once
/// \file
/// Fitting a `Model` from a data set with given hyper-parameters.

#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/model.hpp"
#include "dynkern/solvers/exact.hpp"
#include "dynkern/solvers/nystrom.hpp"
#include "dynkern/solvers/random_features.hpp"

namespace dynkern {

/// Hyper-parameters of one joint's regression.
struct JointSpec {
  KernelParams kernel;
  double lambda = 1e-6;
};

/// The solver `fit_model` uses for every joint.
enum class SolverKind {
  Exact,           ///< exact KRR (solvers/exact.hpp), O(n²) memory
  Nystrom,         ///< Nyström KRR (solvers/nystrom.hpp): expansion over m centres
  RandomFeatures,  ///< random-feature ridge (solvers/random_features.hpp)
};

/// "exact", "nystrom" or "rff".
const char* to_string(SolverKind solver);
/// Parses a solver name; throws `InvalidArgument` naming the accepted names.
SolverKind parse_solver_kind(std::string_view name);

/// Options of `fit_model`.
struct FitOptions {
  /// One spec for every joint, or one per joint (joints with equal kernel
  /// parameters share one Gram matrix; with equal λ also one factorization).
  std::vector<JointSpec> joints;
  /// Divide the q̇, q̈ (rbf: all) input columns by their training standard
  /// deviation (`InputScaling::fit`). Off: the kernels see the raw inputs.
  bool scale_inputs = false;
  /// Learn (τ − mean)/std per joint (`TargetScaling::fit`). Off: raw targets.
  bool standardize_targets = false;
  SolverKind solver = SolverKind::Exact;
  ExactOptions exact;
  NystromOptions nystrom;        ///< used when solver == Nystrom
  RandomFeatureOptions features; ///< used when solver == RandomFeatures
};

/// Outcome of `fit_model`.
struct FitResult {
  Status status = Status::NotComputed;
  std::string message;  ///< actionable text when not successful
  Model model;          ///< finalized when successful
  /// Nyström: the largest jitter ε added to a K_mm over the parts (0 if none).
  double jitter = 0.0;
  /// Nyström: centres of the first part; random features: its feature count.
  Index rank = 0;
};

/// KRR per joint (SPEC §3) on `train` (which must have torques) with the
/// solver of `options.solver`; joints with equal kernel parameters share one
/// part (one Gram matrix, centre set or feature map).
/// Throws `InvalidArgument` for invalid options or data; numerical failure
/// is a status.
FitResult fit_model(const Dataset& train, const FitOptions& options);

}  // namespace dynkern
