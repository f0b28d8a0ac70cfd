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
/// With `MeanFitting::Joint` and a kernel, the back-fitted model is then
/// refitted jointly (`fit_jointly`).
FitResult fit_with_mean(const Dataset& train, const MeanOptions& mean, const SolverOptions& solver,
                        const std::function<FitResult(const Dataset&)>& kernel_fit);

/// The joint solve (src/model/joint_mean.cpp): π and the kernel parts of
/// `backfit` (a successful back-fit: `first`, then its kernel parts on
/// the residual) at their joint optimum, with the same kernels, λ, taper
/// radii and scalings. The result's model has no rigid-body part yet.
FitResult fit_jointly(const Dataset& train, const MeanOptions& mean, const SolverOptions& solver,
                      const MeanFit& first, const FitResult& backfit);

/// Throws InvalidArgument: the mean's identification runs on one process, so
/// the distributed fits (more than one rank) refuse FitOptions::mean.
[[noreturn]] void refuse_distributed_mean();

}  // namespace dynkern::detail
