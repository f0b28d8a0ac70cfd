// The cross-validation driver: one for every solver (docs/design.md,
// "Models, parts and solvers"). `cross_validate` reads as its steps: check
// the data, deal the folds, enumerate the candidates, let the solver's
// session compute their errors, choose per output.
#include "dynkern/selection/cv.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/selection/folds.hpp"
#include "model/mean_fit.hpp"
#include "core/numbers.hpp"
#include "core/progress.hpp"

namespace dynkern {

namespace {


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

// Where a CV's data live (docs/distributed.md): all on this process (both
// null), spread over ranks (`rows`: this rank's; every configuration
// collective), or all on every rank with the configurations shared out over
// `share` (round-robin).
struct Spread {
  const distributed::Partition* rows = nullptr;
  const distributed::Communicator* share = nullptr;
  const distributed::Communicator* comm() const { return rows != nullptr ? rows->comm : share; }
  // Runs `work` here, or on every rank with the outcome agreed.
  template <class Work>
  void run(Work&& work) const {
    if (comm() == nullptr) {
      work();
    } else {
      comm()->run(work);
    }
  }
};

// `e` from rank `root` to every rank of `comm`.
void broadcast_errors(const distributed::Communicator& comm, int root, CvErrors& e) {
  std::vector<double> head = {static_cast<double>(e.status), static_cast<double>(e.message.size()),
                              static_cast<double>(e.mse.size())};
  for (const Matrix& m : e.mse) head.insert(head.end(), {static_cast<double>(m.rows()), static_cast<double>(m.cols())});
  std::int64_t length = static_cast<std::int64_t>(head.size());
  comm.broadcast(&length, sizeof length, root);
  head.resize(static_cast<std::size_t>(length));
  comm.broadcast(head.data(), head.size() * sizeof(double), root);
  e.status = static_cast<Status>(static_cast<int>(head[0]));
  e.message.resize(static_cast<std::size_t>(head[1]));
  comm.broadcast(e.message.data(), e.message.size(), root);
  e.mse.resize(static_cast<std::size_t>(head[2]));
  for (std::size_t a = 0; a < e.mse.size(); ++a) {
    e.mse[a].resize(static_cast<Index>(head[3 + 2 * a]), static_cast<Index>(head[4 + 2 * a]));
    comm.broadcast(e.mse[a].data(), static_cast<std::size_t>(e.mse[a].size()) * sizeof(double), root);
  }
}

// Runs the solver's session over every configuration and appends one
// candidate per (configuration, radius, λ) to `result`; returns the message
// of the first configuration that failed as a whole ("" if none).
std::string evaluate_candidates(const Configs& configs, const MatrixCRef& X, CvSession& session, const CvOptions& o,
                                CvResult& result, const Spread& spread = {}) {
  const std::vector<double>& lambdas = result.grid.lambda;
  const std::vector<double>& radii = result.grid.taper_radius;
  const auto axis = std::max<std::size_t>(radii.size(), 1);
  const int total = static_cast<int>(configs.count()) * o.folds;
  int done = 0;
  std::size_t next = 0;  // the configuration's number
  std::string first_failure;
  for (std::size_t s = 0; s < configs.selections.size(); ++s) {
    const std::vector<KernelParams>& list = configs.per_selection[s];
    if (list.empty()) continue;
    // Features do not depend on σ: prepare once per selection (pol and rbfs share the layout).
    const PointSet points = Kernel(list.front()).prepare(X);
    for (const KernelParams& params : list) {
      // mkl: the trace scale of all training inputs (all ranks' when spread)
      const Kernel kernel =
          spread.rows != nullptr ? Kernel(params).fitted_to(*spread.rows, points) : Kernel(params).fitted_to(points);
      CvErrors e;
      if (spread.share == nullptr) {
        e = session.errors(kernel, points);
      } else {  // configuration `next` is evaluated by rank next mod P and sent to all
        const int owner = static_cast<int>(next % static_cast<std::size_t>(spread.share->size()));
        spread.share->run([&] {
          if (spread.share->rank() == owner) e = session.errors(kernel, points);
        });
        broadcast_errors(*spread.share, owner, e);
      }
      ++next;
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

namespace {

// The k-th smallest (0-based) of every rank's values (each ≥ 0, not NaN):
// bisection over the bit patterns of non-negative doubles, which order as
// the values do, with one collective count per step (at most 64 steps).
double kth_smallest(const distributed::Communicator& comm, const std::vector<double>& values, std::int64_t k) {
  std::uint64_t lo = 0;
  std::uint64_t hi = 0x7FF0000000000000ULL;  // +inf
  while (lo < hi) {
    const std::uint64_t mid = lo + (hi - lo) / 2;
    double bound = 0.0;
    std::memcpy(&bound, &mid, sizeof bound);
    std::int64_t count = 0;
    for (double v : values) count += v <= bound ? 1 : 0;
    comm.sum(&count, 1);
    if (count >= k + 1) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  double out = 0.0;
  std::memcpy(&out, &lo, sizeof out);
  return out;
}

// The sequence test's verdict from its two medians.
SequenceTest sequence_test(double consecutive, double random) {
  SequenceTest t;
  t.consecutive = consecutive;
  t.random = random;
  t.ratio = t.random > 0.0 ? t.consecutive / t.random : 1.0;
  t.sequential = t.ratio < kSequentialRowsRatio;
  return t;
}

// Folds of `split` for n rows (the global assignment).
std::vector<int> assignment(CvSplit split, Index n, const CvOptions& o) {
  return split == CvSplit::Contiguous ? contiguous_folds(n, o.folds) : kfold_assignment(n, o.folds, o.seed);
}

// The split `o` asks for, and why; Auto from the sequence test `test()`.
template <class Test>
FoldLayout resolve_split(const CvOptions& o, const Test& test) {
  FoldLayout f;
  f.split = o.split;
  if (o.split == CvSplit::Auto) {
    const SequenceTest t = test();
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, "%.3g", t.ratio);
    f.split = t.sequential ? CvSplit::Contiguous : CvSplit::Random;
    f.reason = std::string("auto: consecutive rows are ") + ratio +
               " times as far apart as random pairs (median squared distance), " +
               (t.sequential ? "a time series: contiguous blocks" : "not a time series: random folds");
  } else {
    f.reason = std::string("--cv-split ") + to_string(o.split);
  }
  return f;
}

}  // namespace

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
  return sequence_test(median(std::move(consecutive)), median(std::move(random)));
}

SequenceTest detect_sequential_rows(const distributed::Partition& rows, const MatrixCRef& X) {
  const Index n = rows.total;
  if (n < 3) return {};
  const distributed::Communicator& comm = *rows.comm;
  // Column scales over all rows (two sums, as on one process).
  Vector mean = X.colwise().sum().transpose();
  comm.sum(mean.data(), static_cast<std::size_t>(mean.size()));
  mean /= static_cast<double>(n);
  Vector squares(X.cols());
  for (Index c = 0; c < X.cols(); ++c) squares[c] = (X.col(c).array() - mean[c]).square().sum();
  comm.sum(squares.data(), static_cast<std::size_t>(squares.size()));
  Vector inv_sd = Vector::Zero(X.cols());
  for (Index c = 0; c < X.cols(); ++c) {
    const double sd = std::sqrt(squares[c] / static_cast<double>(n));
    inv_sd[c] = sd > 0.0 && std::isfinite(sd) ? 1.0 / sd : 0.0;
  }
  auto dist = [&](const auto& a, const auto& b) { return ((a - b).transpose().cwiseProduct(inv_sd)).squaredNorm(); };
  // Consecutive pairs: this rank's, and the one across its first row (the
  // previous row gathered from its rank).
  const std::vector<std::int64_t> firsts = comm.gather(static_cast<std::int64_t>(rows.first));
  const std::vector<std::int64_t> counts = comm.gather(static_cast<std::int64_t>(rows.count));
  std::vector<Index> before;
  Index mine = -1;
  for (std::size_t r = 0; r < firsts.size(); ++r) {
    if (counts[r] == 0 || firsts[r] == 0) continue;
    if (static_cast<int>(r) == comm.rank()) mine = static_cast<Index>(before.size());
    before.push_back(firsts[r] - 1);
  }
  const Matrix previous = distributed::gather_rows(rows, X, before);
  std::vector<double> consecutive;
  if (mine >= 0) consecutive.push_back(dist(previous.row(mine), X.row(0)));
  for (Index i = 0; i + 1 < X.rows(); ++i) consecutive.push_back(dist(X.row(i), X.row(i + 1)));
  const double consecutive_median = kth_smallest(comm, consecutive, (n - 1) / 2);
  // Random pairs (the same fixed draws as on one process), their rows gathered.
  Rng rng(0x73657175656e6365ULL);
  const Index pairs = std::min<Index>(4096, n);
  std::vector<Index> ends;
  for (Index p = 0; p < pairs; ++p) {
    const auto a = static_cast<Index>(rng.bounded(static_cast<std::uint64_t>(n)));
    auto b = static_cast<Index>(rng.bounded(static_cast<std::uint64_t>(n - 1)));
    if (b >= a) ++b;
    ends.insert(ends.end(), {a, b});
  }
  const Matrix sample = distributed::gather_rows(rows, X, ends);
  std::vector<double> random;
  for (Index p = 0; p < pairs; ++p) random.push_back(dist(sample.row(2 * p), sample.row(2 * p + 1)));
  return sequence_test(consecutive_median, median(std::move(random)));
}

FoldLayout make_folds(const distributed::Partition& rows, const MatrixCRef& X, const CvOptions& o) {
  FoldLayout f = resolve_split(o, [&] { return detect_sequential_rows(rows, X); });
  rows.comm->run([&] {
    const std::vector<int> all = assignment(f.split, rows.total, o);
    f.folds.assign(all.begin() + rows.first, all.begin() + rows.first + rows.count);
  });
  return f;
}

FoldLayout make_folds(const MatrixCRef& X, const CvOptions& o) {
  FoldLayout f = resolve_split(o, [&] { return detect_sequential_rows(X); });
  f.folds = assignment(f.split, X.rows(), o);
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

namespace {

// The steps of `cross_validate`, on data where `spread` says (its
// collective steps agreed on every rank).
CvResult cross_validate_spread(const MatrixCRef& X, const MatrixCRef& Y, const CvOptions& o, const Solver& solver,
                               const Spread& spread) {
  int N = 0;
  spread.run([&] {
    N = check_cv_data(X, Y, o);
    o.grid.validate(o.kernel);
    if (!o.grid.taper_radius.empty() && !solver.uses_taper_radius()) {
      throw_invalid("taper radius grid", std::string("none: only the sparse-lowrank solver takes one, not ") +
                                             to_string(solver.kind()), std::to_string(o.grid.taper_radius.size()) + " values");
    }
  });
  CvResult result;
  result.solver = solver.kind();
  const Configs configs = [&] {
    // The grids come from the first selection (for rbf/rbfs the median
    // heuristic of its features) and serve every selection.
    const JointSelection first(N, o.ignore_q_options.front());
    result.grid = spread.rows != nullptr ? o.grid.with_defaults(o.kernel, *spread.rows, X, first)
                                         : o.grid.with_defaults(o.kernel, X, first);
    return enumerate_configs(result.grid, o, N, o.general_inputs ? static_cast<int>(X.cols()) : 0);
  }();
  if (solver.uses_taper_radius() && result.grid.taper_radius.empty()) {
    result.grid.taper_radius = solver.default_taper_radii(Kernel(configs.per_selection.front().front()).prepare(X));
  }
  FoldLayout layout = spread.rows != nullptr ? make_folds(*spread.rows, X, o) : make_folds(X, o);
  result.folds = std::move(layout.folds);
  result.split = layout.split;
  result.split_reason = std::move(layout.reason);

  const std::vector<double> no_radius;
  const CvData data{X, Y, result.folds, result.grid.lambda, solver.uses_taper_radius() ? result.grid.taper_radius : no_radius,
                    o.center_targets, o.lambda_path, spread.rows};
  const std::unique_ptr<CvSession> session = solver.cross_validation(data);
  const std::string failure = evaluate_candidates(configs, X, *session, o, result, spread);
  result.stats = session->stats();
  if (spread.share != nullptr) {  // each rank counted its own configurations
    CvStats& st = result.stats;
    std::int64_t c[6] = {st.factorizations, st.cg_solves, st.cg_iterations, st.cg_fallbacks, st.analyses, st.failures};
    spread.share->sum(c, 6);
    st = {static_cast<int>(c[0]), static_cast<int>(c[1]), static_cast<int>(c[2]), static_cast<int>(c[3]),
          static_cast<int>(c[4]), static_cast<int>(c[5])};
  }
  spread.run([&] { choose_best(result, Y.cols(), failure, solver); });
  return result;
}

std::vector<Index> all_rows(Index n) {
  std::vector<Index> rows(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) rows[static_cast<std::size_t>(i)] = i;
  return rows;
}

}  // namespace

CvResult cross_validate(const MatrixCRef& X, const MatrixCRef& Y, const CvOptions& o, const Solver& solver) {
  return cross_validate_spread(X, Y, o, solver, {});
}

CvResult cross_validate(const distributed::Partition& rows, const MatrixCRef& X, const MatrixCRef& Y,
                        const CvOptions& options, const Solver& solver) {
  rows.validate();
  const CvDistribution how = solver.cv_distribution();
  rows.comm->run([&] {
    if (how == CvDistribution::None) {
      throw InvalidArgument(std::string("cross-validation with the ") + to_string(solver.kind()) +
                            " solver runs on one process (start it without mpirun, or with -np 1)");
    }
  });
  if (how == CvDistribution::Rows) return cross_validate_spread(X, Y, options, solver, {&rows, nullptr});
  // Candidates: the whole training set on every rank, the configurations shared out.
  const std::vector<Index> all = all_rows(rows.total);
  const Matrix Xa = distributed::gather_rows(rows, X, all);
  const Matrix Ya = distributed::gather_rows(rows, Y, all);
  return cross_validate_spread(Xa, Ya, options, solver, {nullptr, rows.comm});
}

CvResult cross_validate(const MatrixCRef& X, const MatrixCRef& Y, const CvOptions& options) {
  return cross_validate(X, Y, options, *make_solver(SolverOptions{}));
}

namespace {

// fit_model_cv's checks of its data set's layout and its options.
void check_fit_cv(const Dataset& train, const CvOptions& cv, const FitOptions& fit) {
  if (!train.has_tau()) throw_invalid("training data", "torque columns tau1..tauN", "none");
  if (cv.general_inputs && !train.general()) {
    throw InvalidArgument("cv.general_inputs on a robot data set: fit_model_cv takes the layout from the data");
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
}

// The refit of the chosen parameters, the CV record in the model.
FitResult refit(const TrainingData& data, CvResult& r, const CvOptions& o, const Solver& solver,
              const ProgressCallback& progress, CvResult* out) {
  const detail::ProgressScope scope(progress);
  FitResult model = fit_parts(data, r.chosen(), solver);
  if (model.status == Status::Successful) {
    nlohmann::json info;
    info["cv"] = cv_record(r, o, data.dof);
    model.model.info_json = info.dump();
  }
  if (out != nullptr) *out = std::move(r);
  return model;
}

}  // namespace

FitResult fit_model_cv(const Dataset& train, const CvOptions& cv, const FitOptions& fit, CvResult* out) {
  if (!train.has_tau()) throw_invalid("training data", "torque columns tau1..tauN", "none");
  if (fit.mean) {
    // The mean first, the kernels' CV and refit on its residual (FitOptions::mean).
    FitOptions kernels = fit;
    kernels.mean.reset();
    return detail::fit_with_mean(train, *fit.mean, fit,
                                 [&](const Dataset& residual) { return fit_model_cv(residual, cv, kernels, out); });
  }
  check_fit_cv(train, cv, fit);
  const std::unique_ptr<Solver> solver = make_solver(fit);
  const TrainingData data = preprocess(train, fit.scale_inputs, fit.standardize_targets, cv.kernel);
  CvOptions o = cv;
  o.center_targets = fit.standardize_targets;
  o.general_inputs = train.general();
  // Raw targets, centred per fold: standardising by the scale would not change the choice.
  CvResult r = cross_validate(data.X, train.tau, o, *solver);
  return refit(data, r, o, *solver, fit.progress, out);
}

FitResult fit_model_cv(const distributed::LocalDataset& train, const CvOptions& cv, const FitOptions& fit,
                       CvResult* out) {
  const distributed::Partition& rows = train.rows;
  rows.validate();
  if (fit.mean && rows.comm->size() == 1) return fit_model_cv(train.data, cv, fit, out);
  std::unique_ptr<Solver> solver;
  rows.comm->run([&] {
    if (fit.mean) detail::refuse_distributed_mean();
    check_fit_cv(train.data, cv, fit);
    solver = make_solver(fit);
  });
  const TrainingData data = preprocess(rows, train.data, fit.scale_inputs, fit.standardize_targets, cv.kernel);
  CvOptions o = cv;
  o.center_targets = fit.standardize_targets;
  o.general_inputs = train.data.general();
  CvResult r = cross_validate(rows, data.X, train.data.tau, o, *solver);
  return refit(data, r, o, *solver, ProgressCallback{}, out);
}

}  // namespace dynkern
