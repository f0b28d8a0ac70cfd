#pragma once
// Private access to the sparse residual of the sparse + low-rank solver, for
// the tests and benchmarks (the fit builds exactly this matrix).

#include <vector>

#include "dynkern/solvers/sparse_lowrank.hpp"
#include "solvers/sparse_cholesky.hpp"

namespace dynkern::detail {

/// S = (K − Q)∘T over the points `train` (upper triangle with the diagonal),
/// Q the Nyström approximation over the centres `centres` (indices into
/// `train`) with the jitter the fit picks, T the taper of `options`. Throws
/// `InvalidArgument` when K_mm cannot be factorized or the pattern exceeds
/// `options.max_factor_bytes`.
SparseSymmetric tapered_residual(const Kernel& kernel, const PointSet& train, const std::vector<Index>& centres,
                                 double taper_radius, const SparseLowRankOptions& options);

}  // namespace dynkern::detail
