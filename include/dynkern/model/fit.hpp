#pragma once
/// \file
/// Fitting a `Model` from a data set with given hyper-parameters.

#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/model/model.hpp"
#include "dynkern/solvers/exact.hpp"

namespace dynkern {

/// Hyper-parameters of one joint's regression.
struct JointSpec {
  KernelParams kernel;
  double lambda = 1e-6;
};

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
  ExactOptions exact;
};

/// Outcome of `fit_model`.
struct FitResult {
  Status status = Status::NotComputed;
  std::string message;  ///< actionable text when not successful
  Model model;          ///< finalized when successful
};

/// Exact KRR per joint (SPEC §3) on `train` (which must have torques).
/// Throws `InvalidArgument` for invalid options or data; numerical failure
/// is a status.
FitResult fit_model(const Dataset& train, const FitOptions& options);

}  // namespace dynkern
