#include "dynkern/solvers/nystrom.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "dynkern/solvers/exact.hpp"
#include "solvers/lowrank_detail.hpp"

namespace dynkern {

namespace {

using distributed::Partition;

// The factorized centres: their features, L with K_mm + εI = L·Lᵀ, the
// estimated condition number of L·Lᵀ and the formulation it decides.
struct Factored {
  PointSet centres;
  detail::JitteredCholesky chol;
  double condition = 0.0;
  NystromFormulation formulation = NystromFormulation::Whitened;
};

// Collective (detail::factor_centre_gram): the factor is the same bits on every rank.
Factored factor_centres(const Partition& rows, const Kernel& kernel, const PointSet& train,
                        const std::vector<Index>& centres, const NystromOptions& options) {
  detail::CentreFactor c = detail::factor_centre_gram(rows, kernel, train, centres, options.tiles);
  Factored f;
  f.centres = std::move(c.centres);
  f.chol = std::move(c.chol);
  if (f.chol.status != Status::Successful) return f;
  f.formulation = options.formulation;
  if (f.formulation == NystromFormulation::Auto) rows.comm->run([&] { f.condition = detail::condition_estimate(f.chol.l); });
  return f;
}

// Resolves Auto (docs/solvers.md, "Formulation"): the normal form's extra
// rounding in the whitened Gram G is about u·κ·‖G‖ with ‖G‖ ≤ trace G ≤
// Σᵢ k(xᵢ, xᵢ) (since B·Bᵀ ≤ K); it is taken when κ ≤ kNystromNormalMaxCondition
// and that bound is at most 10⁻³ of the smallest λ (so never for λ = 0).
// (f is the same on every rank, so every rank reaches the collective sum or none.)
NystromFormulation resolve_formulation(const Partition& rows, const Factored& f, const Kernel& kernel,
                                       const PointSet& train, const std::vector<double>& lambdas) {
  if (f.formulation != NystromFormulation::Auto) return f.formulation;
  if (!(f.condition <= kNystromNormalMaxCondition)) return NystromFormulation::Whitened;
  const double diag_sum = detail::diagonal_sum(rows, kernel, train);
  const double min_lambda = *std::min_element(lambdas.begin(), lambdas.end());
  const double perturbation = std::numeric_limits<double>::epsilon() * f.condition * diag_sum;
  return perturbation <= 1e-3 * min_lambda ? NystromFormulation::Normal : NystromFormulation::Whitened;
}

// Streams this rank's training rows into `ridge` (with the rows' fold ids
// when `folds` is not null), sums the parts over the ranks (one collective
// call) so that it holds BᵀB and BᵀY over all rows, B = K_nm·L⁻ᵀ, in the
// formulation `f` chose.
void accumulate(const Partition& rows, const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                const int* folds, const Factored& f, const NystromOptions& options, detail::FeatureRidge& ridge) {
  const Index m = f.centres.size();
  const Index block_rows = options.block_rows > 0 ? options.block_rows : detail::default_block_rows(m);
  auto add = [&](Index first, const MatrixCRef& b) {
    if (folds != nullptr) {
      ridge.add(b, targets.middleRows(first, b.rows()), folds + first);
    } else {
      ridge.add(b, targets.middleRows(first, b.rows()));
    }
  };
  rows.comm->run([&] {
    if (f.formulation == NystromFormulation::Whitened) {
      detail::for_each_whitened_block(
          kernel, train, f.centres, f.chol.l, block_rows, [&](Index first, MatrixRef b) { add(first, b); },
          options.tiles);
    } else {
      for_each_row_block(kernel, train, f.centres, block_rows, add, options.tiles);
    }
  });
  ridge.sum_over(*rows.comm);
  if (f.formulation == NystromFormulation::Normal) rows.comm->run([&] { ridge.whiten(f.chol.l); });
}

// Accumulates the ridge parts (F folds, 0 = none) in the formulation `f`
// chose and evaluates them with `evaluate`, which stores its result and says
// whether the system failed. Auto's bound is an estimate: when its normal form
// fails, the parts are accumulated again whitened (f.formulation updated).
// `evaluate`'s verdict must be the same on every rank.
template <class Evaluate>
detail::FeatureRidge accumulate_and_evaluate(const Partition& rows, const Kernel& kernel, const PointSet& train,
                                             const MatrixCRef& targets, const int* folds, int F, Factored& f,
                                             const NystromOptions& options, const Evaluate& evaluate) {
  detail::FeatureRidge ridge(f.centres.size(), targets.cols(), F);
  accumulate(rows, kernel, train, targets, folds, f, options, ridge);
  if (evaluate(ridge) && options.formulation == NystromFormulation::Auto &&
      f.formulation == NystromFormulation::Normal) {
    f.formulation = NystromFormulation::Whitened;
    ridge = detail::FeatureRidge(f.centres.size(), targets.cols(), F);
    accumulate(rows, kernel, train, targets, folds, f, options, ridge);
    evaluate(ridge);
  }
  return ridge;
}

// This rank's rows: as many targets as points, finite; the whole set: ≥ 1 row.
void check_data(const Partition& rows, const PointSet& train, const MatrixCRef& targets) {
  rows.comm->run([&] {
    const Index n = train.size();
    if (rows.total < 1) throw_invalid("training set", ">= 1 sample", "0");
    if (n != rows.count) throw_invalid("training points", std::to_string(rows.count), std::to_string(n));
    if (targets.rows() != n) throw_invalid("targets rows", std::to_string(n), std::to_string(targets.rows()));
    if (targets.cols() < 1) throw_invalid("targets columns", ">= 1", "0");
    if (!targets.allFinite()) throw_invalid("targets", "finite values", "NaN or Inf");
  });
}

// The options (all of them, or the streaming ones of the calls with given
// centres), on every rank alike.
void check_options(const Partition& rows, const NystromOptions& options, bool all_options) {
  rows.comm->run([&] {
    if (all_options) options.validate();
    if (options.block_rows < 0) throw_invalid("block_rows", ">= 0", std::to_string(options.block_rows));
    options.tiles.validate();
  });
}

// One λ per target column (from one or one per column), or a grid (`grid`).
std::vector<double> check_lambda(const Partition& rows, const std::vector<double>& lambda, Index columns, bool grid) {
  std::vector<double> lam;
  rows.comm->run([&] {
    if (grid) {
      if (lambda.empty()) throw_invalid("lambdas", ">= 1 value", "none");
      expand_lambda(lambda, static_cast<Index>(lambda.size()));  // each finite and >= 0
      lam = lambda;
    } else {
      lam = expand_lambda(lambda, columns);
    }
  });
  return lam;
}

// Every entry point's checks, in the order of the single-process calls: the
// partition, the options, the data, the λ values (returned one per column,
// or the grid).
std::vector<double> check_inputs(const Partition& rows, const NystromOptions& options, bool all_options,
                                 const PointSet& train, const MatrixCRef& targets, const std::vector<double>& lambda,
                                 bool grid) {
  rows.validate();
  check_options(rows, options, all_options);
  check_data(rows, train, targets);
  return check_lambda(rows, lambda, targets.cols(), grid);
}

std::vector<Index> choose_centres(const Partition& rows, const Kernel& kernel, const PointSet& train,
                                  const std::vector<double>& lambda, const NystromOptions& options) {
  return detail::choose_centres(rows, kernel, train, options.rank, options.centres, lambda, options.tiles);
}

}  // namespace

const char* to_string(NystromFormulation formulation) {
  switch (formulation) {
    case NystromFormulation::Auto: return "auto";
    case NystromFormulation::Whitened: return "whitened";
    case NystromFormulation::Normal: return "normal";
  }
  return "unknown";
}

NystromFormulation parse_nystrom_formulation(const std::string& name) {
  for (auto f : {NystromFormulation::Auto, NystromFormulation::Whitened, NystromFormulation::Normal}) {
    if (name == to_string(f)) return f;
  }
  throw_invalid("Nystrom formulation", "auto, whitened or normal", "'" + name + "'");
}

bool NystromOptions::is_valid(std::string* why) const {
  return detail::centre_solver_options_valid(rank, block_rows, tiles, centres, why);
}

void NystromOptions::validate() const { throw_unless_valid(*this); }

NystromFit fit_nystrom_with_centres(const Partition& rows, const Kernel& kernel, const PointSet& train,
                                    const MatrixCRef& targets, const std::vector<double>& lambda,
                                    const std::vector<Index>& centres, const NystromOptions& options) {
  const std::vector<double> lam = check_inputs(rows, options, false, train, targets, lambda, false);
  NystromFit fit;
  fit.centres = centres;
  Factored f = factor_centres(rows, kernel, train, centres, options);
  if (f.chol.status != Status::Successful) {
    fit.status = f.chol.status;
    fit.message = f.chol.message;
    return fit;
  }
  fit.jitter = f.chol.jitter;
  fit.condition_estimate = f.condition;
  f.formulation = resolve_formulation(rows, f, kernel, train, lam);
  detail::FeatureRidge::Solution sol;
  accumulate_and_evaluate(rows, kernel, train, targets, nullptr, 0, f, options,
                          [&](const detail::FeatureRidge& ridge) {  // the same on every rank
                            sol = ridge.solve(lam, *rows.comm, options.scalapack_min_rank, options.keep_variance);
                            if (sol.status == Status::Successful) fit.target_quadratic = ridge.target_quadratic(sol, lam);
                            return sol.status != Status::Successful;
                          });
  fit.formulation = f.formulation;
  if (sol.status != Status::Successful) {
    fit.status = sol.status;
    fit.message = sol.message;
    return fit;
  }
  // α = L⁻ᵀ·β (Eigen's triangular solve: single-threaded, deterministic).
  f.chol.l.triangularView<Eigen::Lower>().transpose().solveInPlace(sol.w);
  if (!sol.w.allFinite()) {
    fit.status = Status::NumericalIssue;
    fit.message = "non-finite Nystrom coefficients: increase lambda or use fewer centres";
    return fit;
  }
  fit.alpha = std::move(sol.w);
  if (options.keep_variance) {
    fit.variance = std::move(sol.factors);
    fit.variance.prior = f.chol.l.triangularView<Eigen::Lower>();
  }
  fit.status = Status::Successful;
  return fit;
}

NystromFit fit_nystrom_with_centres(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                    const std::vector<double>& lambda, const std::vector<Index>& centres,
                                    const NystromOptions& options) {
  return fit_nystrom_with_centres(Partition::local(train.size()), kernel, train, targets, lambda, centres, options);
}

NystromFit fit_nystrom(const Partition& rows, const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                       const std::vector<double>& lambda, const NystromOptions& options) {
  const std::vector<double> lam = check_inputs(rows, options, true, train, targets, lambda, false);
  return fit_nystrom_with_centres(rows, kernel, train, targets, lam, choose_centres(rows, kernel, train, lam, options),
                                  options);
}

NystromFit fit_nystrom(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                       const std::vector<double>& lambda, const NystromOptions& options) {
  return fit_nystrom(Partition::local(train.size()), kernel, train, targets, lambda, options);
}

NystromCvErrors nystrom_cv_errors_with_centres(const Partition& rows, const Kernel& kernel, const PointSet& train,
                                               const MatrixCRef& targets, const std::vector<int>& folds,
                                               const std::vector<double>& lambdas, const std::vector<Index>& centres,
                                               const NystromOptions& options) {
  check_inputs(rows, options, false, train, targets, lambdas, true);
  const int F = detail::check_folds(rows, folds);
  NystromCvErrors out;
  out.centres = centres;
  Factored f = factor_centres(rows, kernel, train, centres, options);
  if (f.chol.status != Status::Successful) {
    out.status = f.chol.status;
    out.message = f.chol.message;
    return out;
  }
  out.jitter = f.chol.jitter;
  out.condition_estimate = f.condition;
  f.formulation = resolve_formulation(rows, f, kernel, train, lambdas);
  const detail::FeatureRidge ridge = accumulate_and_evaluate(
      rows, kernel, train, targets, folds.data(), F, f, options, [&](const detail::FeatureRidge& r) {
        out.mse = r.cv_errors(lambdas, &out.failures, *rows.comm);  // failures summed over the ranks
        return out.failures > 0;
      });
  out.formulation = f.formulation;
  out.mean_mse = Matrix::Zero(static_cast<Index>(lambdas.size()), targets.cols());
  for (int h = 0; h < F; ++h) {
    out.mean_mse += static_cast<double>(ridge.count(h)) * out.mse[static_cast<std::size_t>(h)];
  }
  out.mean_mse /= static_cast<double>(rows.total);
  out.status = Status::Successful;
  if (out.failures > 0) {
    out.message = std::to_string(out.failures) + " (fold, lambda) systems were not positive definite (lambda = 0?)";
  }
  return out;
}

NystromCvErrors nystrom_cv_errors_with_centres(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                               const std::vector<int>& folds, const std::vector<double>& lambdas,
                                               const std::vector<Index>& centres, const NystromOptions& options) {
  return nystrom_cv_errors_with_centres(Partition::local(train.size()), kernel, train, targets, folds, lambdas,
                                        centres, options);
}

NystromCvErrors nystrom_cv_errors(const Partition& rows, const Kernel& kernel, const PointSet& train,
                                  const MatrixCRef& targets, const std::vector<int>& folds,
                                  const std::vector<double>& lambdas, const NystromOptions& options) {
  check_inputs(rows, options, true, train, targets, lambdas, true);
  detail::check_folds(rows, folds);
  return nystrom_cv_errors_with_centres(rows, kernel, train, targets, folds, lambdas,
                                        choose_centres(rows, kernel, train, lambdas, options), options);
}

NystromCvErrors nystrom_cv_errors(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                  const std::vector<int>& folds, const std::vector<double>& lambdas,
                                  const NystromOptions& options) {
  return nystrom_cv_errors(Partition::local(train.size()), kernel, train, targets, folds, lambdas, options);
}

double nystrom_kernel_error(const Kernel& kernel, const PointSet& centres, const PointSet& sample,
                            const TileOptions& tiles) {
  if (sample.size() < 1) throw_invalid("sample", ">= 1 point", "0");
  if (centres.size() < 1) throw_invalid("centres", ">= 1 point", "0");
  const Matrix kss = gram_symmetric(kernel, sample, tiles);
  Matrix kmm(centres.size(), centres.size());
  gram_symmetric_into(kernel, centres, kmm, false, tiles);
  const detail::JitteredCholesky chol = detail::factor_with_jitter(kmm);
  if (chol.status != Status::Successful) return std::nan("");
  Matrix b = gram_cross(kernel, sample, centres, tiles);
  detail::solve_right_lower_transposed(chol.l, b);
  const Matrix approx = b * b.transpose();
  return (kss - approx).norm() / kss.norm();
}

double nystrom_kernel_error(const Kernel& kernel, const PointSet& points, const std::vector<Index>& centres,
                            const std::vector<Index>& sample, const TileOptions& tiles) {
  if (sample.empty()) throw_invalid("sample", ">= 1 point", "0");
  if (centres.empty()) throw_invalid("centres", ">= 1", "0");
  return nystrom_kernel_error(kernel, detail::select_rows(points, centres), detail::select_rows(points, sample), tiles);
}

}  // namespace dynkern
