#pragma once
/// \file
/// Exact kernel ridge regression (SPEC §3): α = (K + λI)⁻¹·y per output.

#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/solvers/cholesky.hpp"
#include "dynkern/solvers/variance.hpp"
#include "dynkern/tiles/gram.hpp"

namespace dynkern {

/// Options of the exact solver.
struct ExactOptions {
  TileOptions tiles;
  CholeskyBackend backend = CholeskyBackend::Tiled;
  /// Keep the Cholesky factor of K + λI of every distinct λ in
  /// `ExactFit::variance` (n² doubles each) for the predictive variance.
  bool keep_variance = false;
};

/// Outcome of an exact fit.
struct ExactFit {
  Status status = Status::NotComputed;
  /// When not successful: what happened and what to do ("increase lambda").
  std::string message;
  /// n × k coefficients, column j for output j (empty unless successful).
  Matrix alpha;
  /// yᵀ(K + λI)⁻¹y = yᵀα per output (s² = this / n; solvers/variance.hpp).
  Vector target_quadratic;
  /// With `ExactOptions::keep_variance`: F with F·Fᵀ = K + λI per distinct λ.
  VarianceFactors variance;
};

/// Solves (K + λ_j·I)·α_j = y_j for every column y_j of `targets`, with
/// K = K(train, train) of `kernel` and λ added to the diagonal as is (no
/// scaling by n; scikit-learn's KernelRidge(alpha=λ) convention). The Gram
/// matrix is computed once; columns that share a λ share one Cholesky
/// factorization. `lambda` holds one value for all columns or one per column,
/// each finite and ≥ 0. Memory: one n × n matrix. Time: O(n²·d) for the Gram
/// plus O(n³/3) per distinct λ.
/// Throws `InvalidArgument` on inconsistent sizes or an invalid λ; a
/// factorization failure is reported in `ExactFit::status`.
ExactFit fit_exact(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                   const std::vector<double>& lambda, const ExactOptions& options = {});

/// Distributed exact KRR (docs/distributed.md, "Exact KRR"): `train` and
/// `targets` hold this rank's rows of a training set spread over the ranks of
/// rows.comm as `rows` says. With `Partition::local(n)` this is the call
/// above. Over MPI ranks (builds with DYNKERN_MPI) K + λI lives in
/// ScaLAPACK's 2-D block-cyclic layout (128 × 128 blocks on a process grid as
/// square as P allows): each rank computes the lower part of its own blocks
/// with the tile engine — no rank holds the whole matrix (memory n²/P + n·d
/// doubles per rank: every rank holds all points' features) — and
/// pdpotrf/pdpotrs factor and solve it, once per distinct λ (the blocks
/// recomputed for each λ after the first). α (n × k, global row order) is
/// returned on every rank; it equals the single-process α up to rounding
/// (a different factorization order), and so does `target_quadratic`.
/// `keep_variance` (the n × n factor on one process) is refused over more
/// than one rank (`InvalidArgument`). Collective; errors agreed; `backend`
/// is not used over MPI.
ExactFit fit_exact(const distributed::Partition& rows, const Kernel& kernel, const PointSet& train,
                   const MatrixCRef& targets, const std::vector<double>& lambda, const ExactOptions& options = {});

/// Checks λ values (finite, ≥ 0; one or `outputs` of them) and returns one per output.
std::vector<double> expand_lambda(const std::vector<double>& lambda, Index outputs);

}  // namespace dynkern
