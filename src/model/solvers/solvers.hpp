#pragma once
// The solver strategies (private): one factory per solver, listed in the
// table of src/model/solver.cpp, and what their cross-validation shares.

#include <memory>

#include "dynkern/model/solver.hpp"

namespace dynkern::detail {

std::unique_ptr<Solver> make_exact_solver(const SolverOptions& options);
std::unique_ptr<Solver> make_nystrom_solver(const SolverOptions& options);
std::unique_ptr<Solver> make_random_feature_solver(const SolverOptions& options);
std::unique_ptr<Solver> make_sparse_lowrank_solver(const SolverOptions& options);

/// The targets the one-pass low-rank CV fits: Y, centred by its overall mean
/// when `center` (as the model's target standardisation centres them); with
/// `rows`, Y is this rank's rows and the mean is over all ranks (collective).
Matrix centred_targets(const MatrixCRef& Y, bool center, const distributed::Partition* rows = nullptr);

/// λ·α, column j of α times λ[j]: the training residual (I − S)·Y of a part
/// whose coefficients solve (K̃ + λI)α = Y (`Solver::training_residual`).
Matrix ridge_residual(const Matrix& alpha, const std::vector<double>& lambda);

/// One λ × outputs error matrix of a one-pass CV as `CvErrors` (non-finite
/// entries — overflow — become +inf, as failures).
CvErrors lowrank_cv_errors(Status status, const std::string& message, Matrix mean_mse);

/// The CV session of the one-pass solvers (Nyström, random features): all
/// folds and λ of a configuration from `compute(kernel, points, data,
/// targets)`, which returns the solver's CV errors (`status`, `message`,
/// `mean_mse`, `failures`), on the targets centred once when the data ask.
template <class Compute>
class OnePassCv final : public CvSession {
 public:
  OnePassCv(const CvData& data, Compute compute)
      : data_(data), compute_(std::move(compute)), targets_(centred_targets(data.Y, data.center_targets, data.rows)) {}

  CvErrors errors(const Kernel& kernel, const PointSet& points) override {
    auto e = compute_(kernel, points, data_, targets_);
    stats_.failures += e.failures;
    return lowrank_cv_errors(e.status, e.message, std::move(e.mean_mse));
  }
  const CvStats& stats() const override { return stats_; }

 private:
  CvData data_;
  Compute compute_;
  Matrix targets_;
  CvStats stats_;
};

template <class Compute>
std::unique_ptr<CvSession> make_one_pass_cv(const CvData& data, Compute compute) {
  return std::make_unique<OnePassCv<Compute>>(data, std::move(compute));
}

}  // namespace dynkern::detail
