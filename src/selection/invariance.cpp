#include "dynkern/selection/invariance.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/metrics.hpp"
#include "dynkern/core/random.hpp"

namespace dynkern {

void InvarianceOptions::validate(int dof) const {
  if (joint < 1 || joint > dof) throw_invalid("joint", "in [1, " + std::to_string(dof) + "]", std::to_string(joint));
  if (!(check_fraction > 0.0 && check_fraction < 1.0)) {
    throw_invalid("check fraction", "a value in (0, 1)", format_value(check_fraction));
  }
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) throw_invalid("tolerance", "a finite value >= 0", format_value(tolerance));
  if (folds < 2) throw_invalid("folds", ">= 2", std::to_string(folds));
}

InvarianceReport check_invariance(const Dataset& data, const InvarianceOptions& o) {
  if (!data.has_tau()) throw_invalid("data", "torque columns tau1..tauN", "none");
  o.validate(data.dof);
  const Index n = data.size();
  const Index n_check = static_cast<Index>(std::llround(o.check_fraction * static_cast<double>(n)));
  const Index n_fit = n - n_check;
  if (n_check < 1 || n_fit < 2 * o.folds) {
    throw_invalid("samples", "enough for a held-out part and " + std::to_string(o.folds) + "-fold cross-validation",
                  std::to_string(n));
  }
  Rng rng(o.seed);
  const std::vector<Index> perm = random_permutation(n, rng);
  Dataset fit_part, check_part;
  fit_part.dof = check_part.dof = data.dof;
  fit_part.X.resize(n_fit, data.X.cols());
  fit_part.tau.resize(n_fit, data.dof);
  check_part.X.resize(n_check, data.X.cols());
  check_part.tau.resize(n_check, data.dof);
  for (Index i = 0; i < n; ++i) {
    const Index r = perm[static_cast<std::size_t>(i)];
    if (i < n_fit) {
      fit_part.X.row(i) = data.X.row(r);
      fit_part.tau.row(i) = data.tau.row(r);
    } else {
      check_part.X.row(i - n_fit) = data.X.row(r);
      check_part.tau.row(i - n_fit) = data.tau.row(r);
    }
  }
  FitOptions fit;
  fit.scale_inputs = o.scale_inputs;
  fit.standardize_targets = o.standardize_targets;
  InvarianceReport report;
  report.fit_samples = n_fit;
  report.check_samples = n_check;
  for (int ignoring = 0; ignoring < 2; ++ignoring) {
    CvOptions cv;
    cv.kernel = o.kernel;
    cv.folds = o.folds;
    cv.seed = o.seed;
    cv.ignore_q_options = {ignoring ? std::vector<int>{o.joint} : std::vector<int>{}};
    const FitResult r = fit_model_cv(fit_part, cv, fit);
    if (r.status != Status::Successful) throw std::runtime_error(r.message);
    const ErrorSummary e = prediction_errors(r.model.predict(check_part.X), check_part.tau);
    (ignoring ? report.rms_ignoring : report.rms_using) = e.rms;
    (ignoring ? report.rms_ignoring_all : report.rms_using_all) = e.rms_all;
  }
  report.invariant = true;
  for (int j = 0; j < data.dof; ++j) {
    if (report.rms_ignoring[j] > (1.0 + o.tolerance) * report.rms_using[j]) report.invariant = false;
  }
  return report;
}

}  // namespace dynkern
