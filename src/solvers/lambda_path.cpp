#include "dynkern/solvers/lambda_path.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>

#include "solvers/products.hpp"
#include "solvers/pivot_check.hpp"

namespace dynkern {

namespace {

// L ← lower triangle of K with λ added to the diagonal.
void load_shifted(const MatrixCRef& k, double lambda, Matrix& l) {
  const Index n = k.rows();
#pragma omp parallel for schedule(static)
  for (Index j = 0; j < n; ++j) {
    std::memcpy(l.data() + j + j * n, k.data() + j + j * k.outerStride(), static_cast<std::size_t>(n - j) * sizeof(double));
    l(j, j) += lambda;
  }
}

// Q ← (K + λI)·P.
void apply_shifted(const MatrixCRef& k, double lambda, const Matrix& p, Matrix& q) {
  q = lambda * p;
  detail::add_product_nn(q, k, p, 1.0);
}

// Preconditioned CG on all columns at once (each column its own scalars).
// Returns true when every column converged within `budget` iterations.
bool pcg(const MatrixCRef& k, double lambda, const MatrixCRef& b, const Matrix& l, const LambdaPathOptions& o,
         int budget, Matrix& x, int& iterations) {
  const Index n = b.rows();
  const Index c = b.cols();
  x = b;
  cholesky_solve_in_place(l, x);  // x₀ = M⁻¹b: exact when λ equals the factorized λ
  Matrix r(n, c), z(n, c), p(n, c), q(n, c);
  apply_shifted(k, lambda, x, q);
  r = b - q;
  const Vector bnorm = b.colwise().norm();
  // Largest relative residual over the columns.
  auto worst = [&] {
    double w = 0.0;
    for (Index j = 0; j < c; ++j) {
      const double rel = bnorm[j] > 0.0 ? r.col(j).norm() / bnorm[j] : 0.0;
      w = std::isfinite(rel) ? std::max(w, rel) : std::numeric_limits<double>::infinity();
    }
    return w;
  };
  const double initial = worst();
  if (initial <= o.tolerance) return true;
  z = r;
  cholesky_solve_in_place(l, z);
  p = z;
  Vector rz = (r.array() * z.array()).colwise().sum().transpose();
  for (int it = 1; it <= budget; ++it) {
    ++iterations;
    apply_shifted(k, lambda, p, q);
    for (Index j = 0; j < c; ++j) {
      const double pq = p.col(j).dot(q.col(j));
      if (rz[j] == 0.0) continue;  // this column is already exact
      if (!(pq > 0.0) || !std::isfinite(pq)) return false;  // breakdown: not positive definite here
      const double a = rz[j] / pq;
      x.col(j) += a * p.col(j);
      r.col(j) -= a * q.col(j);
    }
    const double now = worst();
    if (now <= o.tolerance) return x.allFinite();
    // Give up as soon as the observed rate says the budget will not do:
    // a factorization is then cheaper (the decision uses computed residuals
    // only, so it is the same at every thread count).
    if (it >= 2) {
      const double rate = std::pow(now / initial, 1.0 / it);
      if (!(rate < 1.0)) return false;
      const double remaining = std::log(o.tolerance / now) / std::log(rate);
      if (static_cast<double>(it) + remaining > static_cast<double>(budget)) return false;
    }
    z = r;
    cholesky_solve_in_place(l, z);
    for (Index j = 0; j < c; ++j) {
      const double rz_new = r.col(j).dot(z.col(j));
      const double beta = rz[j] == 0.0 ? 0.0 : rz_new / rz[j];
      p.col(j) = z.col(j) + beta * p.col(j);
      rz[j] = rz_new;
    }
  }
  return false;
}

}  // namespace

const char* to_string(LambdaPathMethod method) {
  switch (method) {
    case LambdaPathMethod::Pcg: return "pcg";
    case LambdaPathMethod::Refactor: return "refactor";
  }
  return "unknown";
}

LambdaPathMethod parse_lambda_path_method(const char* name) {
  for (auto m : {LambdaPathMethod::Pcg, LambdaPathMethod::Refactor}) {
    if (std::strcmp(name, to_string(m)) == 0) return m;
  }
  throw_invalid("lambda path method", "pcg or refactor", std::string("'") + name + "'");
}

void LambdaPathOptions::validate() const {
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) throw_invalid("tolerance", "a finite value > 0", format_value(tolerance));
  if (!(iteration_budget_factor > 0.0) || !std::isfinite(iteration_budget_factor)) {
    throw_invalid("iteration_budget_factor", "a finite value > 0", format_value(iteration_budget_factor));
  }
}

std::vector<LambdaSolution> solve_lambda_path(const MatrixCRef& k, const MatrixCRef& b,
                                              const std::vector<double>& lambdas, const LambdaPathOptions& options,
                                              LambdaPathStats* stats) {
  options.validate();
  const Index n = k.rows();
  if (k.cols() != n) throw_invalid("K", "a square matrix", std::to_string(k.rows()) + " x " + std::to_string(k.cols()));
  if (b.rows() != n) throw_invalid("B rows", std::to_string(n), std::to_string(b.rows()));
  for (double l : lambdas) {
    if (!(l >= 0.0) || !std::isfinite(l)) throw_invalid("lambda", "a finite value >= 0", format_value(l));
  }
  LambdaPathStats local;
  LambdaPathStats& st = stats != nullptr ? *stats : local;
  std::vector<LambdaSolution> out(lambdas.size());
  std::vector<std::size_t> order(lambdas.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t c) { return lambdas[a] > lambdas[c]; });

  Matrix l(n, n);
  bool have_factor = false;
  double factor_lambda = 0.0;
  const int budget = std::max(2, static_cast<int>(std::ceil(options.iteration_budget_factor * static_cast<double>(n) /
                                                            static_cast<double>(std::max<Index>(1, b.cols())))));
  auto factor_and_solve = [&](double lambda, LambdaSolution& s) {
    load_shifted(k, lambda, l);
    ++st.factorizations;
    CholeskyInfo info = cholesky_in_place(l, options.backend);
    if (info.status == Status::Successful) {
      const Index p = detail::negligible_pivot(l, k.diagonal().array() + lambda);
      if (p >= 0) info = {Status::NotPositiveDefinite, p};
    }
    have_factor = info.status == Status::Successful;
    factor_lambda = lambda;
    if (!have_factor) {
      s.status = info.status;
      return;
    }
    s.x = b;
    cholesky_solve_in_place(l, s.x);
    s.status = s.x.allFinite() ? Status::Successful : Status::NumericalIssue;
    if (s.status != Status::Successful) s.x.resize(0, 0);
  };

  for (std::size_t idx : order) {
    LambdaSolution& s = out[idx];
    s.lambda = lambdas[idx];
    if (have_factor && s.lambda == factor_lambda) {
      s.x = b;
      cholesky_solve_in_place(l, s.x);
      s.status = Status::Successful;
      continue;
    }
    if (options.method == LambdaPathMethod::Pcg && have_factor) {
      Matrix x;
      if (pcg(k, s.lambda, b, l, options, budget, x, st.cg_iterations)) {
        ++st.cg_solves;
        s.x = std::move(x);
        s.status = Status::Successful;
        continue;
      }
      ++st.cg_fallbacks;
    }
    factor_and_solve(s.lambda, s);
  }
  return out;
}

}  // namespace dynkern
