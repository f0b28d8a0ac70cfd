#pragma once
/// \file
/// Fitting a `Model` from a data set with given hyper-parameters.

#include <optional>
#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/progress.hpp"
#include "dynkern/distributed/data.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/model/mean.hpp"
#include "dynkern/model/model.hpp"
#include "dynkern/model/solver.hpp"

namespace dynkern {

/// Hyper-parameters of one joint's regression: the per-candidate values.
struct JointSpec {
  KernelParams kernel;
  double lambda = 1e-6;
  /// Sparse + low-rank: this joint's taper radius r (finite, > 0; required
  /// by that solver, 0 = none for the others).
  double taper_radius = 0.0;
};

/// Options of `fit_model`: the per-joint hyper-parameters, the preprocessing
/// (fitted once, on the training set, and recorded in the model) and the
/// solver with its settings (the `SolverOptions` base).
struct FitOptions : SolverOptions {
  /// One spec for every joint, or one per joint (joints with equal kernel
  /// parameters share one Gram matrix; with equal λ also one factorization).
  std::vector<JointSpec> joints;
  /// Divide the q̇, q̈ (rbf: all) input columns by their training standard
  /// deviation (`InputScaling::fit`). Off: the kernels see the raw inputs.
  bool scale_inputs = false;
  /// Learn (τ − mean)/std per joint (`TargetScaling::fit`). Off: raw targets.
  bool standardize_targets = false;
  /// A physics mean (model/mean.hpp): π is identified first (back-fitting:
  /// `fit_rigid_body_mean` on the training set), the kernel parts are then
  /// fitted to the residual τ − Y·π (their CV, scaling and solver as without
  /// a mean), and the model adds both. With `joints` empty (and no CV) the
  /// model is the mean alone: identification (`--kernel none`).
  std::optional<MeanOptions> mean;
  /// Progress and interruption (dynkern/core/progress.hpp): called on the
  /// calling thread at the step boundaries of the fit's long stages (the
  /// kernel matrix's row panels, the tiled Cholesky every ~0.2 s, the
  /// Nyström and random-feature row blocks, the sparse + low-rank stages,
  /// each part). An exception it throws propagates out of `fit_model`
  /// unchanged. `fit_model_cv` calls it during the refit (the CV itself
  /// reports through `CvOptions::progress`). Not called by the distributed
  /// overloads. Empty: none, and the stages run without steps.
  ProgressCallback progress;

  /// Everything that can be checked before the data are seen: the solver's
  /// options, each joint spec's kernel parameters (dof 0 = from the data)
  /// and λ, the taper radius where the solver needs one and its absence
  /// where it does not, and one scaling for all joints (scale_inputs with
  /// rbf and non-rbf joints mixed is refused). Throws `InvalidArgument`.
  void validate() const;
};

/// Outcome of `fit_model`.
struct FitResult {
  Status status = Status::NotComputed;
  std::string message;  ///< actionable text when not successful
  Model model;          ///< finalized when successful
  /// What each part's fit did, in model order (the failing part last when not successful).
  std::vector<PartSummary> parts;

  /// The fitted physics mean (when `FitOptions::mean` was given).
  std::optional<MeanFit> mean;
  /// The first part's rank (`PartSummary::rank`; 0 without parts).
  Index rank() const;
  /// The largest jitter over the parts.
  double jitter() const;
};

/// KRR per joint (SPEC §3) on `train` (which must have torques) with the
/// solver of `options.solver`; joints with equal kernel parameters share one
/// part (one Gram matrix, centre set or feature map; sparse + low-rank: also
/// an equal taper radius, one sparse pattern and symbolic analysis).
/// With `options.mean`, the physics mean first and the kernel parts on its
/// residual (`FitOptions::mean`).
/// Throws `InvalidArgument` for invalid options or data; numerical failure
/// is a status.
FitResult fit_model(const Dataset& train, const FitOptions& options);

/// `fit_model` on a training set spread over MPI ranks (`train`: this rank's
/// rows, dynkern/distributed/data.hpp): the preprocessing fitted on all rows,
/// each part fitted collectively by its solver (Nyström and random features
/// streaming each rank's rows, one sum per pass; exact KRR on ScaLAPACK's
/// grid; sparse + low-rank refused). The model is the same on every rank and
/// equals the single-process model up to the order of the sums (1e-10
/// relative). Collective; errors agreed (docs/distributed.md).
FitResult fit_model(const distributed::LocalDataset& train, const FitOptions& options);

/// The step of `fit_model` after the preprocessing: the parts of `specs`
/// (one per joint, dof set) on `data` (inputs and targets already scaled by
/// `data`'s scalings, which the model records). For callers that have
/// preprocessed once (the CV driver's refit).
FitResult fit_parts(const TrainingData& data, const std::vector<JointSpec>& specs, const Solver& solver);

}  // namespace dynkern
