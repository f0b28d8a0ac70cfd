#include "dynkern/selection/sparse_lowrank_cv.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/selection/folds.hpp"

namespace dynkern {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

std::vector<JointSpec> SparseLowRankCvResult::chosen() const {
  std::vector<JointSpec> specs;
  for (int b : best) {
    const SparseLowRankCvCandidate& c = candidates[static_cast<std::size_t>(b)];
    JointSpec s;
    s.kernel = c.kernel;
    s.lambda = c.lambda;
    s.taper_radius = c.taper_radius;
    specs.push_back(s);
  }
  return specs;
}

SparseLowRankCvResult cross_validate_sparse_lowrank(const MatrixCRef& X, const MatrixCRef& Y,
                                                    const SparseLowRankCvOptions& o,
                                                    const SparseLowRankOptions& solver) {
  const Index n = X.rows();
  if (X.cols() < 3 || X.cols() % 3 != 0) throw_invalid("inputs", "3N columns", std::to_string(X.cols()));
  const int N = static_cast<int>(X.cols() / 3);
  if (Y.rows() != n) throw_invalid("targets rows", std::to_string(n), std::to_string(Y.rows()));
  if (Y.cols() < 1) throw_invalid("targets", ">= 1 column", "0");
  if (!X.allFinite() || !Y.allFinite()) throw_invalid("training data", "finite values", "NaN or Inf");
  if (o.ignore_q_options.empty()) throw_invalid("ignore_q options", "at least one joint selection", "none");
  SparseLowRankOptions so = solver;
  so.taper_radius = 1.0;  // the grid's radii are used instead
  so.validate();
  if (so.rank > n) throw_invalid("rank", "<= n = " + std::to_string(n) + " (the number of training samples)", std::to_string(so.rank));
  for (double r : o.taper_radii) {
    if (!(r > 0.0) || !std::isfinite(r)) throw_invalid("taper radius grid", "values > 0", format_value(r));
  }
  std::vector<JointSelection> selections;
  for (const auto& ignored : o.ignore_q_options) selections.emplace_back(N, ignored);
  SparseLowRankCvResult result;
  result.grid = o.grid.with_defaults(o.kernel, X, selections.front());
  result.grid.validate(o.kernel);
  result.folds = kfold_assignment(n, o.folds, o.seed);
  result.taper_radii = o.taper_radii;
  if (result.taper_radii.empty()) {
    KernelParams first = result.grid.kernel_configs(o.kernel, N, selections.front()).front();
    result.taper_radii = taper_radii_for_neighbours(Kernel(first).prepare(X), {16.0, 64.0, 256.0});
  }
  const std::vector<double>& lambdas = result.grid.lambda;
  const std::vector<double>& radii = result.taper_radii;

  std::vector<KernelParams> configs;
  for (const JointSelection& joints : selections) {
    for (const KernelParams& p : result.grid.kernel_configs(o.kernel, N, joints)) configs.push_back(p);
  }
  int done = 0;
  for (const KernelParams& params : configs) {
    const Kernel base(params);
    const PointSet points = base.prepare(X);
    const Kernel kernel = base.fitted_to(points);  // mkl: the trace scale of the whole training set
    const SparseLowRankCvErrors e =
        sparse_lowrank_cv_errors(kernel, points, Y, result.folds, lambdas, radii, so, o.center_targets);
    if (e.status != Status::Successful) {
      throw std::runtime_error("cross-validation of " + kernel.describe() + ": " + e.message);
    }
    result.analyses += e.analyses;
    result.factorizations += e.factorizations;
    result.failures += e.failures;
    for (std::size_t r = 0; r < radii.size(); ++r) {
      for (std::size_t l = 0; l < lambdas.size(); ++l) {
        result.candidates.push_back(
            {kernel.params(), radii[r], lambdas[l], e.mean_mse[r].row(static_cast<Index>(l)).transpose()});
      }
    }
    if (o.progress) o.progress(++done, static_cast<int>(configs.size()));
  }
  for (Index j = 0; j < Y.cols(); ++j) {
    int best = -1;
    double best_mse = kInf;
    for (std::size_t c = 0; c < result.candidates.size(); ++c) {
      const double m = result.candidates[c].mse[j];
      if (m < best_mse) {
        best_mse = m;
        best = static_cast<int>(c);
      }
    }
    if (best < 0) {
      throw std::runtime_error("cross-validation: every sparse + low-rank candidate failed for output " +
                               std::to_string(j + 1) + ": include larger lambda values or smaller taper radii");
    }
    result.best.push_back(best);
  }
  return result;
}

FitResult fit_model_sparse_lowrank_cv(const Dataset& train, const SparseLowRankCvOptions& cv, const FitOptions& fit,
                                      SparseLowRankCvResult* out) {
  if (!train.has_tau()) throw_invalid("training data", "torque columns tau1..tauN", "none");
  const Matrix X = fit.scale_inputs ? InputScaling::fit(train.X, cv.kernel).apply(train.X) : train.X;
  SparseLowRankCvOptions o = cv;
  o.center_targets = fit.standardize_targets;
  SparseLowRankCvResult r = cross_validate_sparse_lowrank(X, train.tau, o, fit.sparse);
  FitOptions f = fit;
  f.solver = SolverKind::SparseLowRank;
  f.joints = r.chosen();
  FitResult model = fit_model(train, f);
  if (model.status == Status::Successful) {
    nlohmann::json chosen = nlohmann::json::array();
    for (int j = 0; j < train.dof; ++j) {
      const SparseLowRankCvCandidate& c = r.candidates[static_cast<std::size_t>(r.best[static_cast<std::size_t>(j)])];
      nlohmann::json e = {{"joint", j + 1},
                          {"sigma", c.kernel.sigma},
                          {"lambda", c.lambda},
                          {"taper_radius", c.taper_radius},
                          {"ignore_q", c.kernel.ignore_q},
                          {"validation_mse", c.mse[j]}};
      if (c.kernel.type == KernelType::Mkl) {
        e["sigma_rbfs"] = c.kernel.sigma_rbfs;
        e["delta"] = c.kernel.delta;
      }
      chosen.push_back(e);
    }
    nlohmann::json info;
    info["cv"] = {{"solver", "sparse-lowrank"},
                  {"folds", o.folds},
                  {"seed", o.seed},
                  {"kernel", to_string(o.kernel)},
                  {"rank", fit.sparse.rank},
                  {"grid",
                   {{"sigma", r.grid.sigma},
                    {"sigma_rbfs", r.grid.sigma_rbfs},
                    {"delta", r.grid.delta},
                    {"lambda", r.grid.lambda},
                    {"taper_radius", r.taper_radii}}},
                  {"chosen", chosen},
                  {"analyses", r.analyses},
                  {"factorizations", r.factorizations},
                  {"failures", r.failures}};
    model.model.info_json = info.dump();
  }
  if (out != nullptr) *out = std::move(r);
  return model;
}

}  // namespace dynkern
