#include "dynkern/selection/cv.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/selection/folds.hpp"
#include "dynkern/tiles/gram.hpp"
#include "solvers/products.hpp"

namespace dynkern {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Median of ‖φ(x) − φ(x')‖²/2 over the pairs of a fixed, seeded subsample
// (the "median heuristic" bandwidth of a Gaussian kernel).
double median_half_sq_distance(const PointSet& p) {
  const Index n = p.size();
  const Index m = std::min<Index>(n, 256);
  Rng rng(0x6d656469616eULL);  // fixed: the grid must not depend on any user seed
  std::vector<Index> idx = random_permutation(n, rng);
  idx.resize(static_cast<std::size_t>(m));
  std::vector<double> d;
  d.reserve(static_cast<std::size_t>(m * (m - 1) / 2));
  for (Index a = 0; a < m; ++a) {
    for (Index b = a + 1; b < m; ++b) {
      d.push_back(0.5 * (p.features.row(idx[static_cast<std::size_t>(a)]) - p.features.row(idx[static_cast<std::size_t>(b)])).squaredNorm());
    }
  }
  if (d.empty()) return 1.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  const double med = d[d.size() / 2];
  return med > 0.0 && std::isfinite(med) ? med : 1.0;
}

std::vector<double> scaled(const std::vector<double>& multipliers, double s) {
  std::vector<double> v;
  for (double m : multipliers) v.push_back(m * s);
  return v;
}

void check_grid(const std::vector<double>& g, const char* name, double lo, bool lo_open, double hi) {
  if (g.empty()) throw_invalid(name, "at least one value", "an empty grid");
  for (double v : g) {
    const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
    if (!ok) {
      throw_invalid(name, std::string("values ") + (lo_open ? "> " : ">= ") + format_value(lo) +
                              (std::isfinite(hi) ? " and <= " + format_value(hi) : ""), format_value(v));
    }
  }
}

// out(i, j) = w1·A(rows_i, cols_j) + w2·B(rows_i, cols_j) (B optional).
void gather(const Matrix& a, double w1, const Matrix* b, double w2, const std::vector<Index>& rows,
            const std::vector<Index>& cols, Matrix& out) {
  out.resize(static_cast<Index>(rows.size()), static_cast<Index>(cols.size()));
  const Index nr = out.rows();
#pragma omp parallel for schedule(static)
  for (Index j = 0; j < out.cols(); ++j) {
    const Index cj = cols[static_cast<std::size_t>(j)];
    const double* ca = a.col(cj).data();
    double* o = out.col(j).data();
    if (b == nullptr) {
      for (Index i = 0; i < nr; ++i) o[i] = w1 * ca[rows[static_cast<std::size_t>(i)]];
    } else {
      const double* cb = b->col(cj).data();
      for (Index i = 0; i < nr; ++i) {
        const Index r = rows[static_cast<std::size_t>(i)];
        o[i] = w1 * ca[r] + w2 * cb[r];
      }
    }
  }
}

Matrix gather_rows(const MatrixCRef& m, const std::vector<Index>& rows) {
  Matrix out(static_cast<Index>(rows.size()), m.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Index>(i)) = m.row(rows[i]);
  return out;
}

}  // namespace

CvGrid CvGrid::defaults(KernelType type, const MatrixCRef& X, const JointSelection& joints) {
  CvGrid g;
  g.lambda = {1e-10, 1e-7, 1e-5, 1e-3, 1e-1, 10.0};
  const std::vector<double> pol_sigma = {0.25, 1.0, 4.0, 16.0};
  switch (type) {
    case KernelType::Pol: g.sigma = pol_sigma; break;
    case KernelType::Rbf: {
      const RbfKernel k(joints.dof(), 1.0, joints);
      g.sigma = scaled({0.5, 2.0, 8.0, 32.0}, median_half_sq_distance(k.prepare(X)));
      break;
    }
    case KernelType::Rbfs: {
      const RbfsKernel k(joints.dof(), 1.0, joints);
      g.sigma = scaled({0.5, 2.0, 8.0, 32.0}, median_half_sq_distance(k.prepare(X)));
      break;
    }
    case KernelType::Mkl: {
      const RbfsKernel k(joints.dof(), 1.0, joints);
      g.sigma = {1.0, 4.0};
      g.sigma_rbfs = scaled({2.0, 8.0}, median_half_sq_distance(k.prepare(X)));
      g.delta = {0.1, 0.5, 0.9};
      break;
    }
  }
  return g;
}

CvGrid CvGrid::with_defaults(KernelType type, const MatrixCRef& X, const JointSelection& joints) const {
  CvGrid g = *this;
  const bool need = g.sigma.empty() || g.lambda.empty() ||
                    (type == KernelType::Mkl && (g.sigma_rbfs.empty() || g.delta.empty()));
  if (!need) return g;
  const CvGrid d = defaults(type, X, joints);
  if (!g.median_multiples.empty() && type != KernelType::Pol) {
    // The same s as the defaults use: rbf on the raw map, rbfs (and mkl's rbfs part) on (cos q, sin q, q̇, q̈).
    const double s = type == KernelType::Rbf ? median_half_sq_distance(RbfKernel(joints.dof(), 1.0, joints).prepare(X))
                                             : median_half_sq_distance(RbfsKernel(joints.dof(), 1.0, joints).prepare(X));
    if (type == KernelType::Mkl) {
      if (g.sigma_rbfs.empty()) g.sigma_rbfs = scaled(g.median_multiples, s);
    } else if (g.sigma.empty()) {
      g.sigma = scaled(g.median_multiples, s);
    }
  }
  if (g.sigma.empty()) g.sigma = d.sigma;
  if (g.lambda.empty()) g.lambda = d.lambda;
  if (type == KernelType::Mkl) {
    if (g.sigma_rbfs.empty()) g.sigma_rbfs = d.sigma_rbfs;
    if (g.delta.empty()) g.delta = d.delta;
  }
  return g;
}

void CvGrid::validate(KernelType type) const {
  if (!median_multiples.empty()) {
    if (type == KernelType::Pol) throw_invalid("median multiples", "rbf, rbfs or mkl (pol's sigma has no median heuristic)", "pol");
    check_grid(median_multiples, "median multiples", 0.0, true, kInf);
  }
  check_grid(sigma, "sigma grid", 0.0, true, kInf);
  check_grid(lambda, "lambda grid", 0.0, false, kInf);
  if (type == KernelType::Mkl) {
    check_grid(sigma_rbfs, "sigma_rbfs grid", 0.0, true, kInf);
    check_grid(delta, "delta grid", 0.0, false, 1.0);
    for (const auto& [sp, sr] : sigma_pairs) {
      check_grid({sp}, "sigma pair (pol)", 0.0, true, kInf);
      check_grid({sr}, "sigma pair (rbfs)", 0.0, true, kInf);
    }
  }
}

std::vector<std::pair<double, double>> CvGrid::mkl_pairs() const {
  std::vector<std::pair<double, double>> pairs = sigma_pairs;
  if (pairs.empty()) {
    for (double sp : sigma) {
      for (double sr : sigma_rbfs) pairs.emplace_back(sp, sr);
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return pairs;
}

std::vector<KernelParams> CvGrid::kernel_configs(KernelType type, int dof, const JointSelection& joints) const {
  KernelParams base;
  base.type = type;
  base.dof = dof;
  base.ignore_q = joints.ignored();
  std::vector<KernelParams> configs;
  if (type == KernelType::Mkl) {
    for (const auto& [sp, sr] : mkl_pairs()) {
      for (double d : delta) {
        KernelParams p = base;
        p.sigma = sp;
        p.sigma_rbfs = sr;
        p.delta = d;
        configs.push_back(p);
      }
    }
  } else {
    for (double s : sigma) {
      KernelParams p = base;
      p.sigma = s;
      configs.push_back(p);
    }
  }
  return configs;
}

std::vector<JointSpec> CvResult::chosen() const {
  std::vector<JointSpec> specs;
  for (int b : best) {
    const CvCandidate& c = candidates[static_cast<std::size_t>(b)];
    specs.push_back({c.kernel, c.lambda});
  }
  return specs;
}

CvResult cross_validate(const MatrixCRef& X, const MatrixCRef& Y, const CvOptions& o) {
  const Index n = X.rows();
  if (X.cols() < 3 || X.cols() % 3 != 0) throw_invalid("inputs", "3N columns", std::to_string(X.cols()));
  const int N = static_cast<int>(X.cols() / 3);
  if (Y.rows() != n) throw_invalid("targets rows", std::to_string(n), std::to_string(Y.rows()));
  if (Y.cols() < 1) throw_invalid("targets", ">= 1 column", "0");
  if (!X.allFinite() || !Y.allFinite()) throw_invalid("training data", "finite values", "NaN or Inf");
  if (o.ignore_q_options.empty()) throw_invalid("ignore_q options", "at least one joint selection", "none");
  std::vector<JointSelection> selections;
  for (const auto& ignored : o.ignore_q_options) selections.emplace_back(N, ignored);
  CvResult result;
  // The grids come from the first selection (for rbf/rbfs the median
  // heuristic of its features) and serve every selection.
  result.grid = o.grid.with_defaults(o.kernel, X, selections.front());
  result.grid.validate(o.kernel);
  result.folds = kfold_assignment(n, o.folds, o.seed);
  const CvGrid& g = result.grid;

  // Kernel configurations (everything but λ), in a fixed order.
  std::vector<KernelParams> configs;
  for (const JointSelection& joints : selections) {
    for (const KernelParams& p : g.kernel_configs(o.kernel, N, joints)) configs.push_back(p);
  }
  const std::size_t nl = g.lambda.size();
  const Index k = Y.cols();
  std::vector<Vector> sse(configs.size() * nl, Vector::Zero(k));

  std::vector<std::vector<Index>> train_idx(static_cast<std::size_t>(o.folds));
  std::vector<std::vector<Index>> valid_idx(static_cast<std::size_t>(o.folds));
  for (int f = 0; f < o.folds; ++f) {
    train_idx[static_cast<std::size_t>(f)] = fold_indices(result.folds, f, false);
    valid_idx[static_cast<std::size_t>(f)] = fold_indices(result.folds, f, true);
  }
  const int total_units = static_cast<int>(configs.size()) * o.folds;
  int done_units = 0;

  Matrix krr;
  Matrix kfr;
  // Evaluates one kernel configuration whose full Gram is w1·A (+ w2·B per fold).
  auto evaluate = [&](std::size_t config, const Matrix& a, const Vector* pol_diag, const Matrix* b, double delta) {
    for (int f = 0; f < o.folds; ++f) {
      const auto& R = train_idx[static_cast<std::size_t>(f)];
      const auto& F = valid_idx[static_cast<std::size_t>(f)];
      double w1 = 1.0;
      double w2 = 0.0;
      if (b != nullptr) {
        double trace = 0.0;
        for (Index i : R) trace += (*pol_diag)[i];
        w1 = delta * static_cast<double>(R.size()) / trace;  // δ · n_R / tr K_pol[R]
        w2 = 1.0 - delta;
      }
      gather(a, w1, b, w2, R, R, krr);
      gather(a, w1, b, w2, F, R, kfr);
      Matrix yr = gather_rows(Y, R);
      const Matrix yf = gather_rows(Y, F);
      Vector offset = Vector::Zero(k);
      if (o.center_targets) {
        offset = yr.colwise().mean().transpose();
        yr.rowwise() -= offset.transpose();
      }
      LambdaPathStats stats;
      const std::vector<LambdaSolution> sols = solve_lambda_path(krr, yr, g.lambda, o.lambda_path, &stats);
      result.path.factorizations += stats.factorizations;
      result.path.cg_solves += stats.cg_solves;
      result.path.cg_iterations += stats.cg_iterations;
      result.path.cg_fallbacks += stats.cg_fallbacks;
      for (std::size_t l = 0; l < nl; ++l) {
        Vector& s = sse[config * nl + l];
        if (sols[l].status != Status::Successful) {
          s.setConstant(kInf);
          continue;
        }
        Matrix pred = yf;  // pred = yf − (Kfr·α + offset): the residual
        detail::add_product_nn(pred, kfr, sols[l].x, -1.0);
        pred.rowwise() -= offset.transpose();
        s += pred.array().square().colwise().sum().matrix().transpose();
      }
      ++done_units;
      if (o.progress) o.progress(done_units, total_units);
    }
  };

  // Low-rank solvers: one pass over the data per configuration gives every fold and λ.
  auto evaluate_lowrank = [&](std::size_t config, const PointSet& points) {
    const Kernel kern = Kernel(configs[config]).fitted_to(points);
    Matrix targets = Y;
    if (o.center_targets) targets.rowwise() -= Y.colwise().mean();
    Matrix mean_mse;
    Status status;
    std::string message;
    if (o.solver == SolverKind::Nystrom) {
      const NystromCvErrors e = nystrom_cv_errors(kern, points, targets, result.folds, g.lambda, o.nystrom);
      mean_mse = e.mean_mse;
      status = e.status;
      message = e.message;
    } else {
      const RandomFeatureCvErrors e = random_feature_cv_errors(kern, X, targets, result.folds, g.lambda, o.features);
      mean_mse = e.mean_mse;
      status = e.status;
      message = e.message;
    }
    for (std::size_t l = 0; l < nl; ++l) {
      Vector& s = sse[config * nl + l];
      if (status != Status::Successful || mean_mse.rows() != static_cast<Index>(nl)) {
        s.setConstant(kInf);
      } else {
        s = mean_mse.row(static_cast<Index>(l)).transpose();  // already a mean (see below)
        for (Index j = 0; j < k; ++j) {
          if (!std::isfinite(s[j])) s[j] = kInf;
        }
      }
    }
    done_units += o.folds;
    if (o.progress) o.progress(done_units, total_units);
  };

  std::size_t config = 0;
  for (const JointSelection& joints : selections) {
    // Features do not depend on σ: prepare once per selection (pol and rbfs share the layout).
    const PointSet points = Kernel(configs[config]).prepare(X);
    if (o.solver != SolverKind::Exact) {
      const std::size_t per_selection = configs.size() / selections.size();
      for (std::size_t c = 0; c < per_selection; ++c, ++config) evaluate_lowrank(config, points);
      continue;
    }
    if (o.kernel == KernelType::Mkl) {
      Matrix kp;
      Vector dp;
      double kp_sigma = 0.0;  // σ of the pol Gram in `kp` (0: none yet)
      for (const auto& [sp, sr] : g.mkl_pairs()) {
        if (kp_sigma != sp) {
          kp = gram_symmetric(PolKernel(N, sp, joints), points, o.tiles);
          dp = kp.diagonal();
          kp_sigma = sp;
        }
        const Matrix kr = gram_symmetric(RbfsKernel(N, sr, joints), points, o.tiles);
        for (double d : g.delta) evaluate(config++, kp, &dp, &kr, d);
      }
    } else {
      for (std::size_t c = 0; c < g.sigma.size(); ++c, ++config) {
        const Matrix kk = gram_symmetric(Kernel(configs[config]), points, o.tiles);
        evaluate(config, kk, nullptr, nullptr, 0.0);
      }
    }
  }

  for (std::size_t c = 0; c < configs.size(); ++c) {
    for (std::size_t l = 0; l < nl; ++l) {
      // The exact path accumulates squared errors; the low-rank paths return means.
      const Vector& e = sse[c * nl + l];
      CvCandidate cand{configs[c], g.lambda[l], o.solver == SolverKind::Exact ? Vector(e / static_cast<double>(n)) : e};
      result.candidates.push_back(std::move(cand));
    }
  }
  for (Index j = 0; j < k; ++j) {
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
      throw std::runtime_error("cross-validation: every candidate failed for output " + std::to_string(j + 1) +
                               " (K + lambda*I not numerically positive definite): include larger lambda values");
    }
    result.best.push_back(best);
  }
  return result;
}

FitResult fit_model_cv(const Dataset& train, const CvOptions& cv, const FitOptions& fit, CvResult* out) {
  if (!train.has_tau()) throw_invalid("training data", "torque columns tau1..tauN", "none");
  const Matrix X = fit.scale_inputs ? InputScaling::fit(train.X, cv.kernel).apply(train.X) : train.X;
  CvOptions o = cv;
  o.center_targets = fit.standardize_targets;
  o.solver = fit.solver;
  o.nystrom = fit.nystrom;
  o.features = fit.features;
  CvResult r = cross_validate(X, train.tau, o);
  FitOptions f = fit;
  f.joints = r.chosen();
  FitResult model = fit_model(train, f);
  if (model.status == Status::Successful) {
    nlohmann::json info;
    nlohmann::json chosen = nlohmann::json::array();
    for (int j = 0; j < train.dof; ++j) {
      const CvCandidate& c = r.candidates[static_cast<std::size_t>(r.best[static_cast<std::size_t>(j)])];
      nlohmann::json e = {{"joint", j + 1}, {"sigma", c.kernel.sigma}, {"lambda", c.lambda},
                          {"ignore_q", c.kernel.ignore_q}, {"validation_mse", c.mse[j]}};
      if (c.kernel.type == KernelType::Mkl) {
        e["sigma_rbfs"] = c.kernel.sigma_rbfs;
        e["delta"] = c.kernel.delta;
      }
      chosen.push_back(e);
    }
    info["cv"] = {{"folds", o.folds},
                  {"solver", to_string(o.solver)},
                  {"seed", o.seed},
                  {"kernel", to_string(o.kernel)},
                  {"grid", {{"sigma", r.grid.sigma}, {"sigma_rbfs", r.grid.sigma_rbfs}, {"sigma_pairs", r.grid.sigma_pairs},
                            {"delta", r.grid.delta}, {"lambda", r.grid.lambda}}},
                  {"chosen", chosen},
                  {"lambda_path", {{"factorizations", r.path.factorizations}, {"cg_solves", r.path.cg_solves},
                                   {"cg_iterations", r.path.cg_iterations}, {"cg_fallbacks", r.path.cg_fallbacks}}}};
    model.model.info_json = info.dump();
  }
  if (out != nullptr) *out = std::move(r);
  return model;
}

}  // namespace dynkern
