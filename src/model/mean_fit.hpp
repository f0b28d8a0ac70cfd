#pragma once
// The one place a physics mean is combined with kernel parts (private):
// `fit_model` and `fit_model_cv` both call it (model/mean.hpp).
#include <functional>

#include "dynkern/model/fit.hpp"

namespace dynkern::detail {

/// Fits the mean to `train`, then `kernel_fit` (empty: no kernel, the mean
/// alone) to the residual τ − Y·π, and returns the model with both (the
/// rigid-body part last) and the mean's record in `info_json` ("mean").
/// `store_variance` (`SolverOptions::store_variance`) keeps the mean's
/// parameter covariance as `MeanOptions::keep_variance` does.
FitResult fit_with_mean(const Dataset& train, const MeanOptions& mean, bool store_variance,
                        const std::function<FitResult(const Dataset&)>& kernel_fit);

/// Throws InvalidArgument: the mean's identification runs on one process, so
/// the distributed fits (more than one rank) refuse FitOptions::mean.
[[noreturn]] void refuse_distributed_mean();

}  // namespace dynkern::detail
