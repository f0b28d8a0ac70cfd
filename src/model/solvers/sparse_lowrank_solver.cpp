// The sparse + low-rank solver strategy (solvers/sparse_lowrank.hpp): the
// fit of one part at its taper radius, and cross-validation over the taper
// radius × λ of each kernel configuration from one basis and pattern.
#include <string>

#include "dynkern/core/error.hpp"
#include "model/solvers/solvers.hpp"

namespace dynkern::detail {

namespace {

class SparseLowRankCv final : public CvSession {
 public:
  SparseLowRankCv(const CvData& data, const SparseLowRankOptions& options) : data_(data), options_(options) {}

  CvErrors errors(const Kernel& kernel, const PointSet& points) override {
    SparseLowRankCvErrors e = sparse_lowrank_cv_errors(kernel, points, data_.Y, data_.folds, data_.lambdas, data_.radii,
                                                       options_, data_.center_targets);
    stats_.analyses += e.analyses;
    stats_.factorizations += e.factorizations;
    stats_.failures += e.failures;
    CvErrors out{e.status, e.message, {}};
    if (e.status == Status::Successful) {
      for (Matrix& m : e.mean_mse) out.mse.push_back(lowrank_cv_errors(Status::Successful, "", std::move(m)).mse.front());
    }
    return out;
  }
  const CvStats& stats() const override { return stats_; }

 private:
  CvData data_;
  SparseLowRankOptions options_;
  CvStats stats_;
};

class SparseLowRankSolver final : public Solver {
 public:
  explicit SparseLowRankSolver(const SparseLowRankOptions& options) : options_(options) { options_.validate(); }
  SolverKind kind() const override { return SolverKind::SparseLowRank; }
  bool uses_taper_radius() const override { return true; }
  std::vector<double> default_taper_radii(const PointSet& points) const override {
    return taper_radii_for_neighbours(points, {16.0, 64.0, 256.0});
  }

  PartFit fit(const PartProblem& p) const override {
    SparseLowRankFit f = fit_sparse_lowrank(p.kernel, p.points, p.Y, p.lambda, p.taper_radius, options_);
    PartFit out;
    out.status = f.status;
    out.message = f.message;
    out.summary = PartSummary{p.joints, p.kernel.describe(), SparseLowRankSummary{p.taper_radius, f.jitter, f.stats}};
    if (f.status != Status::Successful) return out;
    PartVariance variance{signal_variance(f.target_quadratic, p.X.rows()), std::move(f.variance)};
    out.part = SparseLowRankPart{p.kernel, p.joints, p.lambda, f.taper, p.X(f.centres, Eigen::all),
                                 std::move(f.centre_weights), Matrix(p.X), std::move(f.alpha),
                                 std::move(f.residual_basis), {}, {}, {}, std::move(variance)};
    return out;
  }

  std::unique_ptr<CvSession> cross_validation(const CvData& data) const override {
    if (options_.rank > data.X.rows()) {
      throw_invalid("rank", "<= n = " + std::to_string(data.X.rows()) + " (the number of training samples)",
                    std::to_string(options_.rank));
    }
    return std::make_unique<SparseLowRankCv>(data, options_);
  }
  std::string failure_hint() const override {
    return "every sparse + low-rank system failed: include larger lambda values or smaller taper radii";
  }
  double kernel_error(const ModelPart& part, const MatrixCRef& sample) const override {
    const SparseLowRankPart& p = std::get<SparseLowRankPart>(part);
    return sparse_lowrank_kernel_error(p.kernel, p.prepared_centres, p.kernel.prepare(sample), p.taper, options_.tiles);
  }
  // Y − K̃α = λα for α = (K̃ + λI)⁻¹Y, K̃ the low-rank plus tapered residual kernel.
  Matrix training_residual(ModelPart part, const PartProblem& problem) const override {
    return ridge_residual(std::get<SparseLowRankPart>(part).alpha, problem.lambda);
  }

 private:
  SparseLowRankOptions options_;
};

}  // namespace

std::unique_ptr<Solver> make_sparse_lowrank_solver(const SolverOptions& options) {
  SparseLowRankOptions o = options.sparse;
  o.keep_variance = options.store_variance;
  return std::make_unique<SparseLowRankSolver>(o);
}

}  // namespace dynkern::detail
