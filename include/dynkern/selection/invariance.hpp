#pragma once
/// \file
/// A check on data, not a guess: does ignoring a joint's angle cost accuracy?
/// (When gravity is parallel to joint 1's axis the torques do not depend on q₁.)

#include <cstdint>

#include "dynkern/io/csv.hpp"
#include "dynkern/selection/cv.hpp"

namespace dynkern {

struct InvarianceOptions {
  int joint = 1;                 ///< the 1-based joint whose angle is tested
  KernelType kernel = KernelType::Rbfs;
  int folds = 3;                 ///< cross-validation folds on the fitting part
  double check_fraction = 0.3;   ///< share of the samples held out to compare the two models
  std::uint64_t seed = 0;        ///< split and fold seed
  /// Ignoring the angle "costs accuracy" for a joint when its held-out RMS
  /// grows by more than this fraction (0.1 = 10 %).
  double tolerance = 0.1;
  bool scale_inputs = true;      ///< as `FitOptions::scale_inputs` (on: the check is meant for raw logs)
  bool standardize_targets = true;
  /// Throws `InvalidArgument` naming the first invalid field.
  void validate(int dof) const;
};

struct InvarianceReport {
  Index fit_samples = 0, check_samples = 0;
  Vector rms_using;     ///< per joint: held-out RMS of the model that uses the angle
  Vector rms_ignoring;  ///< per joint: held-out RMS of the model that ignores it
  double rms_using_all = 0, rms_ignoring_all = 0;
  /// Ignoring the angle raises no joint's RMS by more than the tolerance.
  bool invariant = false;
};

/// Splits `data` (seeded), cross-validates and fits the kernel on the
/// fitting part twice — using and ignoring the joint's angle — and compares
/// the two models on the held-out part. O(cost of two `fit_model_cv`).
InvarianceReport check_invariance(const Dataset& data, const InvarianceOptions& options);

}  // namespace dynkern
