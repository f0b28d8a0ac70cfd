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
#include "dynkern/solvers/sparse_lowrank.hpp"

namespace dynkern {

/// Hyper-parameters of one joint's regression.
struct JointSpec {
  KernelParams kernel;
  double lambda = 1e-6;
  /// Sparse + low-rank: this joint's taper radius r (0: `FitOptions::sparse.taper_radius`).
  double taper_radius = 0.0;
};

/// The solver `fit_model` uses for every joint.
enum class SolverKind {
  Exact,           ///< exact KRR (solvers/exact.hpp), O(n²) memory
  Nystrom,         ///< Nyström KRR (solvers/nystrom.hpp): expansion over m centres
  RandomFeatures,  ///< random-feature ridge (solvers/random_features.hpp)
  SparseLowRank,   ///< Nyström plus a tapered sparse residual (solvers/sparse_lowrank.hpp)
};

/// "exact", "nystrom", "rff" or "sparse-lowrank".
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
  SparseLowRankOptions sparse;   ///< used when solver == SparseLowRank (per-joint radii: JointSpec)
};

/// Outcome of `fit_model`.
struct FitResult {
  Status status = Status::NotComputed;
  std::string message;  ///< actionable text when not successful
  Model model;          ///< finalized when successful
  /// Nyström: the largest jitter ε added to a K_mm over the parts (0 if none).
  double jitter = 0.0;
  /// Nyström: the formulation used — Whitened if any part used it, else
  /// Normal — and the largest estimated condition number of K_mm + εI.
  NystromFormulation formulation = NystromFormulation::Whitened;
  double condition_estimate = 0.0;
  /// Nyström, sparse + low-rank: centres of the first part; random features: its feature count.
  Index rank = 0;
  /// Sparse + low-rank: what each part's fit did (nnz, fill, memory, times), in part order.
  std::vector<SparseLowRankStats> sparse_stats;
};

/// KRR per joint (SPEC §3) on `train` (which must have torques) with the
/// solver of `options.solver`; joints with equal kernel parameters share one
/// part (one Gram matrix, centre set or feature map; sparse + low-rank: also
/// an equal taper radius, one sparse pattern and symbolic analysis).
/// Throws `InvalidArgument` for invalid options or data; numerical failure
/// is a status.
FitResult fit_model(const Dataset& train, const FitOptions& options);

}  // namespace dynkern
