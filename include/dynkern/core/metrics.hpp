#pragma once
/// \file
/// Prediction error measures (SPEC §5): RMS and peak error per joint and over
/// all joints, and their dB forms; normalised MSE (MSE / target variance,
/// the nMSE/SMSE of the robot-learning literature) per joint.

#include "dynkern/core/types.hpp"

namespace dynkern {

/// Errors of predictions against targets (both n × N). Computed on scaled
/// values, so that every measure is finite whenever it is representable:
/// targets and errors near 1e308 give finite RMS, peak and nMSE (only `mse`,
/// the square of the RMS, can overflow). An error that itself overflows
/// (a prediction of +inf, or 1e308 − (−1e308)) makes the measures of its
/// joint +inf; `finite()` tells.
struct ErrorSummary {
  Vector rms;            ///< per joint: sqrt(mean over samples of e²)
  Vector peak;           ///< per joint: max over samples of |e|
  Vector mse;            ///< per joint: mean of e² (= rms²)
  /// per joint: normalised MSE = mse / (population variance of the target
  /// column); NaN ("n/a") when that column is constant (variance 0): no
  /// normalisation exists then
  Vector nmse;
  double nmse_mean = 0.0; ///< mean of `nmse` over the joints where it is defined; NaN when none is
  double rms_all = 0.0;  ///< sqrt(mean over samples and joints of e²)
  double peak_all = 0.0; ///< max over samples and joints of |e|

  /// Every measure finite, `nmse` aside where it is NaN (undefined).
  bool finite() const;
};

/// Throws `InvalidArgument` when the shapes differ or there are no rows. O(n·N).
ErrorSummary prediction_errors(const MatrixCRef& predicted, const MatrixCRef& target);

/// The summary of per-joint RMS errors `rms`, peak errors `peak` and
/// population standard deviations of the targets `sd` (NaN for a constant
/// target; all N entries): what `prediction_errors` computes from them (also
/// used by the distributed version, dynkern/distributed/metrics.hpp). O(N).
ErrorSummary error_summary(const Vector& rms, const Vector& peak, const Vector& sd);

/// 20·log10(value) (−inf for 0).
double to_db(double value);

}  // namespace dynkern
