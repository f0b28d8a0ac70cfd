#pragma once
// Dense symmetric positive definite solves on a ScaLAPACK process grid
// (private; builds with DYNKERN_MPI): the distributed exact KRR and the
// large-m Nyström ridge solve. scalapack_serial.cpp stands in otherwise.

#include <vector>

#include "dynkern/distributed/communicator.hpp"
#include "dynkern/solvers/exact.hpp"
#include "solvers/lowrank_detail.hpp"

namespace dynkern::distributed::detail {

/// Wall-clock seconds of the phases of `fit_exact_scalapack` (this rank's;
/// summed over the λ groups), for the benchmark (bench/bench_distributed.cpp).
struct ScalapackTimes {
  double gram = 0.0;    ///< this rank's blocks of K + λI
  double factor = 0.0;  ///< pdpotrf
  double solve = 0.0;   ///< pdpotrs and the gathering of α
};

/// True when `comm` can run ScaLAPACK (an MPI communicator).
bool scalapack_available(const Communicator& comm);

/// Exact KRR on a ScaLAPACK grid over the ranks of rows.comm: K + λI in the
/// 2-D block-cyclic layout (each rank computes its own blocks' lower part
/// with the tile engine; no rank holds the whole matrix), pdpotrf and
/// pdpotrs per distinct λ (the Gram recomputed for each λ after the first),
/// α gathered on every rank (n × k, global row order). `train`, `targets`:
/// this rank's rows. Collective; errors agreed.
ExactFit fit_exact_scalapack(const Partition& rows, const Kernel& kernel, const PointSet& train,
                             const MatrixCRef& targets, const std::vector<double>& lambda,
                             const ExactOptions& options, ScalapackTimes* times = nullptr);

/// Solves (G + λ_j I) w_j = C_j (G: m × m lower triangle and C: m × k, the
/// same on every rank) with pdpotrf/pdpotrs on a grid over `comm`; W on
/// every rank. Collective.
dynkern::detail::FeatureRidge::Solution solve_ridge_scalapack(const Communicator& comm, const Matrix& g,
                                                              const Matrix& c, const std::vector<double>& lambda);

}  // namespace dynkern::distributed::detail
