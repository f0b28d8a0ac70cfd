#pragma once
/// \file
/// Prediction errors (dynkern/core/metrics.hpp) over rows spread across ranks.

#include "dynkern/core/metrics.hpp"
#include "dynkern/distributed/communicator.hpp"

namespace dynkern::distributed {

/// `prediction_errors` of every rank's rows together (this rank's: the
/// n_r × N `predicted` and `target`, n_r ≥ 0), the same on every rank. With
/// one process it is `prediction_errors` itself; otherwise its passes (peaks
/// and extremes, sums of values scaled by their largest magnitude, peak
/// deviations, scaled squared deviations) each reduce over the ranks — sums
/// in rank order, maxima — so the values equal the single-process ones up to
/// the order of the sums (relative 1e-15), constant targets included (nMSE
/// NaN). Four reductions of O(N) doubles. Collective; throws
/// `InvalidArgument` (agreed) on mismatched shapes or when no rank has a row.
ErrorSummary prediction_errors(const Communicator& comm, const MatrixCRef& predicted, const MatrixCRef& target);

}  // namespace dynkern::distributed
