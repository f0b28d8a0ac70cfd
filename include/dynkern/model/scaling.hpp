#pragma once
/// \file
/// Optional input scaling and target standardisation (SPEC §3), recorded in
/// the model so prediction applies exactly what training did.

#include "dynkern/core/types.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/kernels/kernel.hpp"

namespace dynkern {

/// x_scaled[c] = x[c] / divisor[c] over the 3N input columns. Empty = identity.
struct InputScaling {
  Vector divisor;

  bool empty() const { return divisor.size() == 0; }
  /// Applies the scaling to the rows of X (n × 3N); identity when empty.
  Matrix apply(const MatrixCRef& X) const;

  /// Training standard deviations of the q̇ and q̈ columns — and for rbf also
  /// of the q columns (pol and rbfs need q in radians for their cos/sin
  /// features). A constant column keeps divisor 1 (nothing to scale).
  static InputScaling fit(const MatrixCRef& X, KernelType kernel);
};

/// τ = offset + scale·f(x) per joint: the kernel model f learns standardised
/// targets (τ − offset)/scale. Empty = identity.
struct TargetScaling {
  Vector offset;
  Vector scale;

  bool empty() const { return offset.size() == 0; }
  /// (τ − offset)/scale per column; identity when empty.
  Matrix standardise(const MatrixCRef& tau) const;
  /// offset + scale·f per column, in place; identity when empty.
  void restore(MatrixRef f) const;

  /// Per-joint training mean and standard deviation (1 for a constant joint).
  static TargetScaling fit(const MatrixCRef& tau);
};

/// A training set after the model's preprocessing — input scaling and target
/// standardisation, each fitted once on the training set and recorded in the
/// model — as the solvers see it.
struct TrainingData {
  int dof = 0;          ///< N joints (general data: k outputs)
  int inputs = 0;       ///< general data: the input width d; 0 = the robot layout
  InputScaling input;   ///< empty unless requested
  TargetScaling target; ///< empty unless requested
  Matrix X;             ///< n × 3N (or n × d): input.apply(raw inputs)
  Matrix Y;             ///< n × N (or n × k): target.standardise(raw torques)
  /// Distributed training sets: this rank's rows (X and Y hold them); comm
  /// null when every row is on this process.
  distributed::Partition rows;
};

/// Fits the requested scalings on the training set — the input scaling for
/// the kernel family `kernel` (rbf also scales q; on general data, every
/// column) — and applies them. O(n·N).
TrainingData preprocess(const Dataset& train, bool scale_inputs, bool standardize_targets, KernelType kernel);

/// As `preprocess` for a training set spread over ranks (`local`: this
/// rank's rows of `rows`): the scalings fitted on all rows — per-column sums
/// added over the ranks in rank order, the same two passes (mean, then
/// squared deviations) as on one process, so equal to its scalings up to
/// that order — applied to this rank's rows. Collective (docs/distributed.md).
TrainingData preprocess(const distributed::Partition& rows, const Dataset& local, bool scale_inputs,
                        bool standardize_targets, KernelType kernel);

}  // namespace dynkern
