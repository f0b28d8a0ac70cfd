// The cross-validation driver: one for every solver (docs/design.md,
// "Models, parts and solvers"). `cross_validate` reads as its steps: check
// the data, deal the folds, enumerate the candidates, let the solver's
// session compute their errors, choose per output.
#include "dynkern/selection/cv.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/selection/folds.hpp"
#include "model/mean_fit.hpp"

namespace dynkern {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The data checks of every solver's CV; returns N (0 on general inputs).
int check_cv_data(const MatrixCRef& X, const MatrixCRef& Y, const CvOptions& o) {
  if (o.general_inputs) {
    if (o.kernel != KernelType::Rbf) {
      throw_invalid("kernel", std::string("rbf on general inputs; ") + to_string(o.kernel) + " needs the robot layout",
                    to_string(o.kernel));
    }
    if (o.ignore_q_options.size() != 1 || !o.ignore_q_options.front().empty()) {
      throw_invalid("ignore_q options", "none on general inputs (no joint angles)",
                    std::to_string(o.ignore_q_options.size()) + " selections");
    }
    if (X.cols() < 1) throw_invalid("inputs", ">= 1 column", "0");
  } else if (X.cols() < 3 || X.cols() % 3 != 0) {
    throw_invalid("inputs", "3N columns", std::to_string(X.cols()));
  }
  if (Y.rows() != X.rows()) throw_invalid("targets rows", std::to_string(X.rows()), std::to_string(Y.rows()));
  if (Y.cols() < 1) throw_invalid("targets", ">= 1 column", "0");
  if (!X.allFinite() || !Y.allFinite()) throw_invalid("training data", "finite values", "NaN or Inf");
  if (!Y.array().square().allFinite()) {
    throw_invalid("targets", "magnitudes whose squares are finite (|tau| < 1e154; rescale the torques)",
                  format_value(Y.cwiseAbs().maxCoeff()));
  }
  if (o.ignore_q_options.empty()) throw_invalid("ignore_q options", "at least one joint selection", "none");
  return o.general_inputs ? 0 : static_cast<int>(X.cols() / 3);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The candidates' kernel configurations, selection by selection.
struct Configs {
  std::vector<JointSelection> selections;
  std::vector<std::vector<KernelParams>> per_selection;
  std::size_t count() const {
    std::size_t c = 0;
    for (const auto& s : per_selection) c += s.size();
    return c;
  }
};

Configs enumerate_configs(const CvGrid& grid, const CvOptions& o, int N, int inputs) {
  Configs c;
  for (const auto& ignored : o.ignore_q_options) c.selections.emplace_back(N, ignored);
  for (const JointSelection& joints : c.selections) {
    c.per_selection.push_back(grid.kernel_configs(o.kernel, N, joints, inputs));
  }
  return c;
}

// Runs the solver's session over every configuration and appends one
// candidate per (configuration, radius, λ) to `result`; returns the message
// of the first configuration that failed as a whole ("" if none).
std::string evaluate_candidates(const Configs& configs, const MatrixCRef& X, CvSession& session, const CvOptions& o,
                                CvResult& result) {
  const std::vector<double>& lambdas = result.grid.lambda;
  const std::vector<double>& radii = result.grid.taper_radius;
  const auto axis = std::max<std::size_t>(radii.size(), 1);
  const int total = static_cast<int>(configs.count()) * o.folds;
  int done = 0;
  std::string first_failure;
  for (std::size_t s = 0; s < configs.selections.size(); ++s) {
    const std::vector<KernelParams>& list = configs.per_selection[s];
    if (list.empty()) continue;
    // Features do not depend on σ: prepare once per selection (pol and rbfs share the layout).
    const PointSet points = Kernel(list.front()).prepare(X);
    for (const KernelParams& params : list) {
      const Kernel kernel = Kernel(params).fitted_to(points);  // mkl: the trace scale of all training inputs
      const CvErrors e = session.errors(kernel, points);
      if (e.status != Status::Successful && first_failure.empty()) first_failure = kernel.describe() + ": " + e.message;
      for (std::size_t a = 0; a < axis; ++a) {
        for (std::size_t l = 0; l < lambdas.size(); ++l) {
          CvCandidate c{params, lambdas[l], radii.empty() ? 0.0 : radii[a], {}};
          if (e.status == Status::Successful && a < e.mse.size()) {
            c.mse = e.mse[a].row(static_cast<Index>(l)).transpose();
          }
          result.candidates.push_back(std::move(c));
        }
      }
      done += o.folds;
      if (o.progress) o.progress(done, total);
    }
  }
  return first_failure;
}

// Per output the candidate of least validation error (failed candidates have
// no errors or +inf); throws naming the output and the cause when none is finite.
void choose_best(CvResult& result, Index outputs, const std::string& failure, const Solver& solver) {
  for (Index j = 0; j < outputs; ++j) {
    int best = -1;
    double best_mse = kInf;
    for (std::size_t c = 0; c < result.candidates.size(); ++c) {
      const Vector& mse = result.candidates[c].mse;
      if (mse.size() == outputs && mse[j] < best_mse) {
        best_mse = mse[j];
        best = static_cast<int>(c);
      }
    }
    if (best < 0) {
      throw std::runtime_error("cross-validation: every candidate failed for output " + std::to_string(j + 1) + ": " +
                               (failure.empty() ? solver.failure_hint() : failure));
    }
    result.best.push_back(best);
  }
  // Failed candidates get +inf errors (the record has one per output).
  for (CvCandidate& c : result.candidates) {
    if (c.mse.size() != outputs) c.mse = Vector::Constant(outputs, kInf);
  }
}

nlohmann::json cv_record(const CvResult& r, const CvOptions& o, int dof) {
  using nlohmann::json;
  json chosen = json::array();
  for (int j = 0; j < dof; ++j) {
    const CvCandidate& c = r.candidates[static_cast<std::size_t>(r.best[static_cast<std::size_t>(j)])];
    json e = {{"joint", j + 1}, {"sigma", c.kernel.sigma}, {"lambda", c.lambda},
              {"ignore_q", c.kernel.ignore_q}, {"validation_mse", c.mse[j]}};
    if (c.kernel.type == KernelType::Mkl) {
      e["sigma_rbfs"] = c.kernel.sigma_rbfs;
      e["delta"] = c.kernel.delta;
    }
    if (r.solver == SolverKind::SparseLowRank) e["taper_radius"] = c.taper_radius;
    chosen.push_back(e);
  }
  json grid = {{"sigma", r.grid.sigma}, {"sigma_rbfs", r.grid.sigma_rbfs}, {"sigma_pairs", r.grid.sigma_pairs},
               {"delta", r.grid.delta}, {"lambda", r.grid.lambda}};
  if (r.solver == SolverKind::SparseLowRank) grid["taper_radius"] = r.grid.taper_radius;
  const CvStats& s = r.stats;
  return {{"folds", o.folds},
          {"solver", to_string(r.solver)},
          {"seed", o.seed},
          {"split", to_string(r.split)},
          {"split_reason", r.split_reason},
          {"kernel", to_string(o.kernel)},
          {"grid", grid},
          {"chosen", chosen},
          {"stats", {{"factorizations", s.factorizations}, {"cg_solves", s.cg_solves}, {"cg_iterations", s.cg_iterations},
                     {"cg_fallbacks", s.cg_fallbacks}, {"analyses", s.analyses}, {"failures", s.failures}}}};
}

}  // namespace

const char* to_string(CvSplit split) {
  switch (split) {
    case CvSplit::Auto: return "auto";
    case CvSplit::Random: return "random";
    case CvSplit::Contiguous: return "contiguous";
  }
  return "unknown";
}

CvSplit parse_cv_split(std::string_view name) {
  for (auto s : {CvSplit::Auto, CvSplit::Random, CvSplit::Contiguous}) {
    if (name == to_string(s)) return s;
  }
  throw_invalid("cv split", "one of auto, random, contiguous", "'" + std::string(name) + "'");
}

SequenceTest detect_sequential_rows(const MatrixCRef& X) {
  SequenceTest t;
  const Index n = X.rows();
  if (n < 3) return t;
  Vector inv_sd = Vector::Zero(X.cols());
  for (Index c = 0; c < X.cols(); ++c) {
    const double mean = X.col(c).mean();
    const double sd = std::sqrt((X.col(c).array() - mean).square().mean());
    inv_sd[c] = sd > 0.0 && std::isfinite(sd) ? 1.0 / sd : 0.0;  // constant columns left out
  }
  auto dist = [&](Index a, Index b) { return ((X.row(a) - X.row(b)).transpose().cwiseProduct(inv_sd)).squaredNorm(); };
  std::vector<double> consecutive;
  consecutive.reserve(static_cast<std::size_t>(n - 1));
  for (Index i = 0; i + 1 < n; ++i) consecutive.push_back(dist(i, i + 1));
  Rng rng(0x73657175656e6365ULL);  // fixed: the decision must not depend on any user seed
  std::vector<double> random;
  const Index pairs = std::min<Index>(4096, n);
  for (Index p = 0; p < pairs; ++p) {
    const auto a = static_cast<Index>(rng.bounded(static_cast<std::uint64_t>(n)));
    auto b = static_cast<Index>(rng.bounded(static_cast<std::uint64_t>(n - 1)));
    if (b >= a) ++b;
    random.push_back(dist(a, b));
  }
  t.consecutive = median(std::move(consecutive));
  t.random = median(std::move(random));
  t.ratio = t.random > 0.0 ? t.consecutive / t.random : 1.0;
  t.sequential = t.ratio < kSequentialRowsRatio;
  return t;
}

FoldLayout make_folds(const MatrixCRef& X, const CvOptions& o) {
  FoldLayout f;
  f.split = o.split;
  if (o.split == CvSplit::Auto) {
    const SequenceTest t = detect_sequential_rows(X);
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, "%.3g", t.ratio);
    f.split = t.sequential ? CvSplit::Contiguous : CvSplit::Random;
    f.reason = std::string("auto: consecutive rows are ") + ratio +
               " times as far apart as random pairs (median squared distance), " +
               (t.sequential ? "a time series: contiguous blocks" : "not a time series: random folds");
  } else {
    f.reason = std::string("--cv-split ") + to_string(o.split);
  }
  f.folds = f.split == CvSplit::Contiguous ? contiguous_folds(X.rows(), o.folds) : kfold_assignment(X.rows(), o.folds, o.seed);
  return f;
}

std::vector<JointSpec> CvResult::chosen() const {
  std::vector<JointSpec> specs;
  for (int b : best) {
    const CvCandidate& c = candidates[static_cast<std::size_t>(b)];
    specs.push_back({c.kernel, c.lambda, c.taper_radius});
  }
  return specs;
}

CvResult cross_validate(const MatrixCRef& X, const MatrixCRef& Y, const CvOptions& o, const Solver& solver) {
  const int N = check_cv_data(X, Y, o);
  o.grid.validate(o.kernel);
  if (!o.grid.taper_radius.empty() && !solver.uses_taper_radius()) {
    throw_invalid("taper radius grid", std::string("none: only the sparse-lowrank solver takes one, not ") +
                                           to_string(solver.kind()), std::to_string(o.grid.taper_radius.size()) + " values");
  }
  CvResult result;
  result.solver = solver.kind();
  const Configs configs = [&] {
    // The grids come from the first selection (for rbf/rbfs the median
    // heuristic of its features) and serve every selection.
    result.grid = o.grid.with_defaults(o.kernel, X, JointSelection(N, o.ignore_q_options.front()));
    return enumerate_configs(result.grid, o, N, o.general_inputs ? static_cast<int>(X.cols()) : 0);
  }();
  if (solver.uses_taper_radius() && result.grid.taper_radius.empty()) {
    result.grid.taper_radius = solver.default_taper_radii(Kernel(configs.per_selection.front().front()).prepare(X));
  }
  FoldLayout layout = make_folds(X, o);
  result.folds = std::move(layout.folds);
  result.split = layout.split;
  result.split_reason = std::move(layout.reason);

  const std::vector<double> no_radius;
  const CvData data{X, Y, result.folds, result.grid.lambda, solver.uses_taper_radius() ? result.grid.taper_radius : no_radius,
                    o.center_targets, o.lambda_path};
  const std::unique_ptr<CvSession> session = solver.cross_validation(data);
  const std::string failure = evaluate_candidates(configs, X, *session, o, result);
  result.stats = session->stats();
  choose_best(result, Y.cols(), failure, solver);
  return result;
}

CvResult cross_validate(const MatrixCRef& X, const MatrixCRef& Y, const CvOptions& options) {
  return cross_validate(X, Y, options, *make_solver(SolverOptions{}));
}

FitResult fit_model_cv(const Dataset& train, const CvOptions& cv, const FitOptions& fit, CvResult* out) {
  if (!train.has_tau()) throw_invalid("training data", "torque columns tau1..tauN", "none");
  if (fit.mean) {
    // The mean first, the kernels' CV and refit on its residual (FitOptions::mean).
    FitOptions kernels = fit;
    kernels.mean.reset();
    return detail::fit_with_mean(train, *fit.mean, fit.store_variance,
                                 [&](const Dataset& residual) { return fit_model_cv(residual, cv, kernels, out); });
  }
  if (!fit.joints.empty()) {
    throw_invalid("fit.joints", "empty (fit_model_cv chooses every joint's parameters)",
                  std::to_string(fit.joints.size()) + " specs");
  }
  if (cv.center_targets && !fit.standardize_targets) {
    throw InvalidArgument("cv.center_targets without fit.standardize_targets: fit_model_cv centres the folds' "
                          "targets exactly when the refit standardises them");
  }
  fit.validate();
  const std::unique_ptr<Solver> solver = make_solver(fit);
  const TrainingData data = preprocess(train, fit.scale_inputs, fit.standardize_targets, cv.kernel);
  if (cv.general_inputs && !train.general()) {
    throw InvalidArgument("cv.general_inputs on a robot data set: fit_model_cv takes the layout from the data");
  }
  CvOptions o = cv;
  o.center_targets = fit.standardize_targets;
  o.general_inputs = train.general();
  // Raw targets, centred per fold: standardising by the scale would not change the choice.
  CvResult r = cross_validate(data.X, train.tau, o, *solver);
  FitResult model = fit_parts(data, r.chosen(), *solver);
  if (model.status == Status::Successful) {
    nlohmann::json info;
    info["cv"] = cv_record(r, o, train.outputs());
    model.model.info_json = info.dump();
  }
  if (out != nullptr) *out = std::move(r);
  return model;
}

}  // namespace dynkern
