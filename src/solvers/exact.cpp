#include "dynkern/solvers/exact.hpp"

#include <cmath>
#include <string>

#include "core/progress.hpp"
#include "distributed/scalapack.hpp"
#include "dynkern/core/resources.hpp"
#include "solvers/pivot_check.hpp"

namespace dynkern {

std::vector<double> expand_lambda(const std::vector<double>& lambda, Index outputs) {
  if (lambda.size() != 1 && static_cast<Index>(lambda.size()) != outputs) {
    throw_invalid("lambda", "1 or " + std::to_string(outputs) + " values", std::to_string(lambda.size()));
  }
  for (double l : lambda) {
    if (!(l >= 0.0) || !std::isfinite(l)) throw_invalid("lambda", "a finite value >= 0", format_value(l));
  }
  if (lambda.size() == 1) return std::vector<double>(static_cast<std::size_t>(outputs), lambda[0]);
  return lambda;
}

ExactFit fit_exact(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                   const std::vector<double>& lambda, const ExactOptions& options) {
  const Index n = train.size();
  if (n < 1) throw_invalid("training set", ">= 1 sample", "0");
  if (targets.rows() != n) throw_invalid("targets rows", std::to_string(n), std::to_string(targets.rows()));
  const std::vector<double> lam = expand_lambda(lambda, targets.cols());
  if (!targets.allFinite()) throw_invalid("targets", "finite values", "NaN or Inf");

  require_memory("exact KRR on n = " + std::to_string(n) + " samples (the n x n kernel matrix)",
                 8.0 * static_cast<double>(n) * static_cast<double>(n + 2 * targets.cols()));
  ExactFit fit;
  // K is kept in the strict upper triangle and `diag`; each λ rebuilds the
  // lower triangle from it, so one n × n buffer serves every λ.
  Matrix work(n, n);
  gram_symmetric_into(kernel, train, work, true, options.tiles);
  const Vector diag = work.diagonal();
  if (!diag.allFinite()) {
    fit.status = Status::NumericalIssue;
    fit.message = "the kernel matrix has non-finite entries (check the inputs' magnitudes)";
    return fit;
  }
  fit.alpha.resize(n, targets.cols());
  std::vector<bool> done(lam.size(), false);
  bool lower_is_k = true;  // the first pass uses the freshly mirrored matrix
  for (std::size_t j = 0; j < lam.size(); ++j) {
    if (done[j]) continue;
    std::vector<Index> columns;
    for (std::size_t c = j; c < lam.size(); ++c) {
      if (!done[c] && lam[c] == lam[j]) columns.push_back(static_cast<Index>(c));
    }
    if (!lower_is_k) {
      for (Index c = 0; c < n; ++c) {
        for (Index r = c + 1; r < n; ++r) work(r, c) = work(c, r);
      }
    }
    lower_is_k = false;
    work.diagonal() = diag.array() + lam[j];
    CholeskyInfo info = cholesky_in_place(work, options.backend);
    if (info.status == Status::Successful) {
      const Index p = detail::negligible_pivot(work, diag.array() + lam[j]);
      if (p >= 0) info = {Status::NotPositiveDefinite, p};
    }
    if (info.status != Status::Successful) {
      fit.status = info.status;
      fit.message = "K + lambda*I is not numerically positive definite (lambda = " + format_value(lam[j]) +
                    ", failed at pivot " + std::to_string(info.failed_column + 1) + " of " + std::to_string(n) +
                    "): increase lambda";
      if (info.status == Status::NumericalIssue) {
        fit.message = "the Cholesky factor has non-finite entries (lambda = " + format_value(lam[j]) +
                      "): increase lambda or rescale the inputs";
      }
      fit.alpha.resize(0, 0);
      return fit;
    }
    if (options.keep_variance) {
      fit.variance.lambdas.push_back(lam[j]);
      fit.variance.factors.emplace_back(work.triangularView<Eigen::Lower>());
    }
    Matrix rhs(n, static_cast<Index>(columns.size()));
    for (std::size_t c = 0; c < columns.size(); ++c) rhs.col(static_cast<Index>(c)) = targets.col(columns[c]);
    // cholesky_solve_in_place's two halves, a progress step after each (each
    // streams the n x n factor once: ~0.4 s at n = 20000)
    solve_lower_in_place(work, rhs);
    detail::progress_step(1, 2);
    solve_lower_transpose_in_place(work, rhs);
    detail::progress_step(2, 2);
    if (!rhs.allFinite()) {
      fit.status = Status::NumericalIssue;
      fit.message = "the coefficients are not finite (lambda = " + format_value(lam[j]) + "): increase lambda";
      fit.alpha.resize(0, 0);
      return fit;
    }
    for (std::size_t c = 0; c < columns.size(); ++c) {
      fit.alpha.col(columns[c]) = rhs.col(static_cast<Index>(c));
      done[static_cast<std::size_t>(columns[c])] = true;
    }
  }
  fit.target_quadratic = (targets.array() * fit.alpha.array()).colwise().sum().transpose();
  fit.status = Status::Successful;
  return fit;
}

ExactFit fit_exact(const distributed::Partition& rows, const Kernel& kernel, const PointSet& train,
                   const MatrixCRef& targets, const std::vector<double>& lambda, const ExactOptions& options) {
  rows.validate();
  // One process: the tiled solve (and, asked for, its variance factors).
  if (rows.comm->size() == 1 && (options.keep_variance || !distributed::detail::scalapack_available(*rows.comm))) {
    ExactFit fit;
    rows.comm->run([&] { fit = fit_exact(kernel, train, targets, lambda, options); });
    return fit;
  }
  return distributed::detail::fit_exact_scalapack(rows, kernel, train, targets, lambda, options);
}

}  // namespace dynkern
