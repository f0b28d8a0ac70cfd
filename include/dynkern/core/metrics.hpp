#pragma once
/// \file
/// Prediction error measures (SPEC §5): RMS and peak error per joint and over
/// all joints, and their dB forms; normalised MSE (MSE / target variance,
/// the nMSE/SMSE of the robot-learning literature) per joint.

#include "dynkern/core/types.hpp"

namespace dynkern {

/// Errors of predictions against targets (both n × N).
struct ErrorSummary {
  Vector rms;            ///< per joint: sqrt(mean over samples of e²)
  Vector peak;           ///< per joint: max over samples of |e|
  Vector mse;            ///< per joint: mean of e²
  /// per joint: normalised MSE = mse / (population variance of the target
  /// column); +inf when that variance is 0 and mse > 0, 0 when both are 0
  Vector nmse;
  double nmse_mean = 0.0; ///< mean of `nmse` over the joints
  double rms_all = 0.0;  ///< sqrt(mean over samples and joints of e²)
  double peak_all = 0.0; ///< max over samples and joints of |e|
};

/// Throws `InvalidArgument` when the shapes differ or there are no rows.
ErrorSummary prediction_errors(const MatrixCRef& predicted, const MatrixCRef& target);

/// The summary of per-joint mean squared errors `mse`, population variances
/// of the targets `variance` and peak errors `peak` (all N entries): what
/// `prediction_errors` computes from them (also used by the distributed
/// version, dynkern/distributed/metrics.hpp).
ErrorSummary error_summary(const Vector& mse, const Vector& variance, const Vector& peak);

/// 20·log10(value) (−inf for 0).
double to_db(double value);

}  // namespace dynkern
