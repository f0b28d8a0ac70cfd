// The random-feature solver strategy (solvers/random_features.hpp): a
// one-pass fit and one-pass, fold-subtraction cross-validation.
#include <string>

#include "dynkern/core/error.hpp"
#include "model/solvers/solvers.hpp"

namespace dynkern::detail {

namespace {

class RandomFeatureSolver final : public Solver {
 public:
  explicit RandomFeatureSolver(const RandomFeatureOptions& options) : options_(options) { options_.validate(); }
  SolverKind kind() const override { return SolverKind::RandomFeatures; }

  CvDistribution cv_distribution() const override { return CvDistribution::Rows; }

  PartFit fit(const PartProblem& p) const override {
    RandomFeatureFit f = p.rows != nullptr ? fit_random_features(*p.rows, p.kernel, p.X, p.Y, p.lambda, options_)
                                           : fit_random_features(p.kernel, p.X, p.Y, p.lambda, options_);
    PartFit out;
    out.status = f.status;
    out.message = f.message;
    if (f.status != Status::Successful) return out;
    out.summary = PartSummary{p.joints, p.kernel.describe(), FeatureSummary{f.map.dimension()}};
    const Index samples = p.rows != nullptr ? p.rows->total : p.X.rows();  // over every rank
    PartVariance variance{signal_variance(f.target_quadratic, samples), std::move(f.variance)};
    out.part = FeaturePart{std::move(f.map), p.joints, p.lambda, std::move(f.weights), std::move(variance)};
    return out;
  }

  std::unique_ptr<CvSession> cross_validation(const CvData& data) const override {
    return make_one_pass_cv(data, [options = options_](const Kernel& kernel, const PointSet&, const CvData& d,
                                                       const Matrix& targets) {
      return d.rows != nullptr ? random_feature_cv_errors(*d.rows, kernel, d.X, targets, d.folds, d.lambdas, options)
                               : random_feature_cv_errors(kernel, d.X, targets, d.folds, d.lambdas, options);
    });
  }
  std::string failure_hint() const override {
    return "the feature systems Z^T Z + lambda*I were not positive definite: include larger lambda values";
  }
  double kernel_error(const ModelPart& part, const MatrixCRef& sample) const override {
    return feature_kernel_error(std::get<FeaturePart>(part).map, sample);
  }

 private:
  RandomFeatureOptions options_;
};

}  // namespace

std::unique_ptr<Solver> make_random_feature_solver(const SolverOptions& options) {
  RandomFeatureOptions o = options.features;
  o.keep_variance = options.store_variance;
  return std::make_unique<RandomFeatureSolver>(o);
}

}  // namespace dynkern::detail
