// The Nyström solver strategy (solvers/nystrom.hpp): a one-pass fit and
// one-pass, fold-subtraction cross-validation.
#include <string>

#include "dynkern/core/error.hpp"
#include "model/solvers/solvers.hpp"

namespace dynkern::detail {

namespace {

class NystromSolver final : public Solver {
 public:
  explicit NystromSolver(const NystromOptions& options) : options_(options) { options_.validate(); }
  SolverKind kind() const override { return SolverKind::Nystrom; }

  CvDistribution cv_distribution() const override { return CvDistribution::Rows; }

  PartFit fit(const PartProblem& p) const override {
    NystromFit f = p.rows != nullptr ? fit_nystrom(*p.rows, p.kernel, p.points, p.Y, p.lambda, options_)
                                     : fit_nystrom(p.kernel, p.points, p.Y, p.lambda, options_);
    PartFit out;
    out.status = f.status;
    out.message = f.message;
    if (f.status != Status::Successful) return out;
    out.summary = PartSummary{p.joints, p.kernel.describe(),
                              NystromSummary{f.rank(), f.jitter, f.formulation, f.condition_estimate}};
    Matrix centres = p.rows != nullptr ? distributed::gather_rows(*p.rows, p.X, f.centres)  // from their ranks
                                       : Matrix(p.X(f.centres, Eigen::all));
    const Index samples = p.rows != nullptr ? p.rows->total : p.X.rows();
    PartVariance variance{signal_variance(f.target_quadratic, samples), std::move(f.variance)};
    out.part = ExpansionPart{p.kernel, p.joints, p.lambda, std::move(centres), std::move(f.alpha), {}, std::move(variance)};
    return out;
  }

  std::unique_ptr<CvSession> cross_validation(const CvData& data) const override {
    return make_one_pass_cv(data, [options = options_](const Kernel& kernel, const PointSet& points, const CvData& d,
                                                       const Matrix& targets) {
      return d.rows != nullptr ? nystrom_cv_errors(*d.rows, kernel, points, targets, d.folds, d.lambdas, options)
                               : nystrom_cv_errors(kernel, points, targets, d.folds, d.lambdas, options);
    });
  }
  std::string failure_hint() const override {
    return "the Nystrom systems were not positive definite: include larger lambda values";
  }
  double kernel_error(const ModelPart& part, const MatrixCRef& sample) const override {
    const ExpansionPart& p = std::get<ExpansionPart>(part);
    return nystrom_kernel_error(p.kernel, p.prepared, p.kernel.prepare(sample), options_.tiles);
  }

 private:
  NystromOptions options_;
};

}  // namespace

std::unique_ptr<Solver> make_nystrom_solver(const SolverOptions& options) {
  NystromOptions o = options.nystrom;
  o.keep_variance = options.store_variance;
  return std::make_unique<NystromSolver>(o);
}

}  // namespace dynkern::detail
