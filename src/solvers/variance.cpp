#include "dynkern/solvers/variance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "dynkern/core/error.hpp"

namespace dynkern {

void SparseFactor::validate(const std::string& where) const {
  if (n < 1) throw_invalid(where + " size", ">= 1", std::to_string(n));
  const auto un = static_cast<std::size_t>(n);
  if (perm.size() != un || col_ptr.size() != un + 1) {
    throw_invalid(where + " arrays", std::to_string(n) + " permutation entries and " + std::to_string(n + 1) + " column offsets",
                  std::to_string(perm.size()) + " and " + std::to_string(col_ptr.size()));
  }
  std::vector<bool> seen(un, false);
  for (std::int64_t p : perm) {
    if (p < 0 || p >= n || seen[static_cast<std::size_t>(p)]) {
      throw_invalid(where + " permutation", "a permutation of 0.." + std::to_string(n - 1), "entry " + std::to_string(p));
    }
    seen[static_cast<std::size_t>(p)] = true;
  }
  if (row.size() != value.size() || col_ptr[0] != 0 || col_ptr[un] != static_cast<std::int64_t>(row.size())) {
    throw_invalid(where + " entries", "col_ptr from 0 to nnz = " + std::to_string(row.size()) + " with one value per row index",
                  std::to_string(col_ptr[un]) + " and " + std::to_string(value.size()) + " values");
  }
  for (Index j = 0; j < n; ++j) {
    const std::int64_t b = col_ptr[static_cast<std::size_t>(j)];
    const std::int64_t e = col_ptr[static_cast<std::size_t>(j) + 1];
    if (e <= b || e > col_ptr[un]) throw_invalid(where + " column " + std::to_string(j), "its diagonal entry", "none");
    const auto ub = static_cast<std::size_t>(b);
    if (row[ub] != j || !(value[ub] > 0.0) || !std::isfinite(value[ub])) {
      throw_invalid(where + " column " + std::to_string(j), "a finite positive diagonal entry first",
                    "row " + std::to_string(row[ub]) + ", value " + format_value(value[ub]));
    }
    for (std::int64_t p = b + 1; p < e; ++p) {
      const auto up = static_cast<std::size_t>(p);
      if (row[up] <= row[up - 1] || row[up] >= n || !std::isfinite(value[up])) {
        throw_invalid(where + " column " + std::to_string(j), "ascending rows below the diagonal with finite values",
                      "row " + std::to_string(row[up]));
      }
    }
  }
}

double SparseFactor::forward_norm2(const double* x, double* y) const noexcept {
  for (Index i = 0; i < n; ++i) y[i] = x[perm[static_cast<std::size_t>(i)]];
  double sum = 0.0;
  for (Index j = 0; j < n; ++j) {
    if (y[j] == 0.0) continue;
    const auto b = static_cast<std::size_t>(col_ptr[static_cast<std::size_t>(j)]);
    const auto e = static_cast<std::size_t>(col_ptr[static_cast<std::size_t>(j) + 1]);
    const double yj = y[j] / value[b];
    y[j] = yj;
    sum += yj * yj;
    for (std::size_t p = b + 1; p < e; ++p) y[row[p]] -= value[p] * yj;
  }
  return sum;
}

void SparseFactor::backward(double* y, double* x) const noexcept {
  for (Index j = n - 1; j >= 0; --j) {
    const auto b = static_cast<std::size_t>(col_ptr[static_cast<std::size_t>(j)]);
    const auto e = static_cast<std::size_t>(col_ptr[static_cast<std::size_t>(j) + 1]);
    double s = y[j];
    for (std::size_t p = b + 1; p < e; ++p) s -= value[p] * y[row[p]];
    y[j] = s / value[b];
  }
  for (Index i = 0; i < n; ++i) x[perm[static_cast<std::size_t>(i)]] = y[i];
}

void SparseFactor::solve(double* x, double* work) const noexcept {
  (void)forward_norm2(x, work);
  backward(work, x);
}

Index VarianceFactors::find(double lambda) const {
  for (std::size_t l = 0; l < lambdas.size(); ++l) {
    if (lambdas[l] == lambda) return static_cast<Index>(l);
  }
  return -1;
}

double VarianceFactors::bytes() const {
  double b = 8.0 * static_cast<double>(prior.size());
  for (const Matrix& f : factors) b += 8.0 * static_cast<double>(f.size());
  for (const SparseFactor& s : sparse) b += 8.0 * static_cast<double>(2 * s.n + 1) + 16.0 * static_cast<double>(s.nnz());
  return b;
}

std::vector<double> signal_variance(const Vector& target_quadratic, Index samples) {
  std::vector<double> s(static_cast<std::size_t>(target_quadratic.size()));
  for (Index j = 0; j < target_quadratic.size(); ++j) {
    const double q = target_quadratic[j];
    s[static_cast<std::size_t>(j)] =
        std::isfinite(q) && samples > 0 ? std::max(q, 0.0) / static_cast<double>(samples) : std::numeric_limits<double>::quiet_NaN();
  }
  return s;
}

}  // namespace dynkern
