// The predictive variance shared by the kernel part kinds (parts/variance.hpp).
#include "model/parts/variance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/solvers/cholesky.hpp"

namespace dynkern::detail {

namespace {

std::string shape(const Matrix& a) { return std::to_string(a.rows()) + " x " + std::to_string(a.cols()); }

// A dense factor: dim × dim, finite lower triangle, positive diagonal.
void check_triangle(const Matrix& f, Index dim, const std::string& what) {
  if (f.rows() != dim || f.cols() != dim) {
    throw_invalid(what, std::to_string(dim) + " x " + std::to_string(dim), shape(f));
  }
  for (Index j = 0; j < dim; ++j) {
    if (!(f(j, j) > 0.0) || !std::isfinite(f(j, j))) {
      throw_invalid(what + " diagonal entry " + std::to_string(j + 1), "finite and > 0", format_value(f(j, j)));
    }
    if (!f.col(j).tail(dim - j).allFinite()) throw_invalid(what + " column " + std::to_string(j + 1), "finite", "NaN or Inf");
  }
}

// Column-major packed lower triangle: n(n+1)/2 values.
Vector pack_lower(const Matrix& l) {
  const Index n = l.rows();
  Vector v(n * (n + 1) / 2);
  Index k = 0;
  for (Index j = 0; j < n; ++j) {
    v.segment(k, n - j) = l.col(j).tail(n - j);
    k += n - j;
  }
  return v;
}

Matrix unpack_lower(const Vector& v, Index n) {
  Matrix l = Matrix::Zero(n, n);
  Index k = 0;
  for (Index j = 0; j < n; ++j) {
    l.col(j).tail(n - j) = v.segment(k, n - j);
    k += n - j;
  }
  return l;
}

// Integer arrays travel as doubles (the array section holds binary64 only):
// exact integers in [0, 2^53].
Vector to_doubles(const std::vector<std::int64_t>& v) {
  Vector out(static_cast<Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out[static_cast<Index>(i)] = static_cast<double>(v[i]);
  return out;
}

std::vector<std::int64_t> to_indices(const Matrix& m, const std::string& field) {
  if (m.cols() != 1 && m.size() > 0) throw DataError(field + ": expected an n x 1 array, got " + shape(m));
  std::vector<std::int64_t> out(static_cast<std::size_t>(m.size()));
  for (Index i = 0; i < m.size(); ++i) {
    const double x = m.data()[i];
    if (!(x >= 0.0 && x <= 9007199254740992.0) || x != std::floor(x)) {
      throw DataError(field + ": expected integers in [0, 2^53], got " + format_value(x) + " at entry " + std::to_string(i));
    }
    out[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(x);
  }
  return out;
}

}  // namespace

void check_variance(const PartVariance& v, const std::vector<double>& lambda, const VarianceShape& s,
                    const std::string& where) {
  const std::string w = where + " variance";
  if (!v.signal.empty() && v.signal.size() != lambda.size()) {
    throw_invalid(w + " signal", std::to_string(lambda.size()) + " values (one per joint) or none",
                  std::to_string(v.signal.size()));
  }
  for (double x : v.signal) {
    if (!std::isnan(x) && !(x >= 0.0 && std::isfinite(x))) throw_invalid(w + " signal", "finite values >= 0 (or NaN)", format_value(x));
  }
  const VarianceFactors& f = v.factors;
  if (f.empty()) {
    if (!f.factors.empty() || f.prior.size() > 0 || !f.sparse.empty()) {
      throw_invalid(w + " factors", "none without lambdas", std::to_string(f.factors.size()) + " factors");
    }
    return;
  }
  if (v.signal.empty()) throw_invalid(w + " signal", "one value per joint with the factors", "none");
  const std::size_t L = f.lambdas.size();
  if (f.factors.size() != L || f.sparse.size() != (s.sparse_n > 0 ? L : 0)) {
    throw_invalid(w + " factors", std::to_string(L) + " (one per lambda)",
                  std::to_string(f.factors.size()) + " dense, " + std::to_string(f.sparse.size()) + " sparse");
  }
  for (std::size_t a = 0; a < L; ++a) {
    for (std::size_t b = 0; b < a; ++b) {
      if (f.lambdas[a] == f.lambdas[b]) throw_invalid(w + " lambdas", "distinct values", "repeated " + format_value(f.lambdas[a]));
    }
  }
  for (double l : lambda) {
    if (f.find(l) < 0) throw_invalid(w + " lambdas", "a factor for every joint's lambda", "none for " + format_value(l));
  }
  for (std::size_t a = 0; a < L; ++a) check_triangle(f.factors[a], s.dim, w + " factor " + std::to_string(a + 1));
  if (s.prior) {
    check_triangle(f.prior, s.dim, w + " prior factor");
  } else if (f.prior.size() > 0) {
    throw_invalid(w + " prior factor", "none for this solver", shape(f.prior));
  }
  for (std::size_t a = 0; a < f.sparse.size(); ++a) {
    const std::string what = w + " sparse factor " + std::to_string(a + 1);
    if (f.sparse[a].n != s.sparse_n) throw_invalid(what + " size", std::to_string(s.sparse_n), std::to_string(f.sparse[a].n));
    f.sparse[a].validate(what);
  }
}

std::string missing_variance(const PartVariance& v, const std::vector<double>& lambda) {
  bool record = v.signal.size() == lambda.size();
  for (double s : v.signal) record = record && std::isfinite(s);
  if (!record) {
    return "no predictive variance stored (no variance record: a format-1 file, or lambda = 0 with a low-rank solver)";
  }
  for (double l : lambda) {
    if (v.factors.empty() || v.factors.find(l) < 0) {
      return "no predictive variance stored (fitted without SolverOptions::store_variance, fit --store-variance)";
    }
  }
  return {};
}

bool has_variance(const PartVariance& v, const std::vector<double>& lambda) { return missing_variance(v, lambda).empty(); }

JointVariances joint_variances(const PartVariance& v, const std::vector<double>& lambda) {
  JointVariances out{std::vector<double>(lambda.size(), std::nan("")), std::vector<double>(lambda.size(), std::nan(""))};
  if (v.signal.size() != lambda.size()) return out;
  for (std::size_t c = 0; c < lambda.size(); ++c) {
    out.signal[c] = v.signal[c];
    out.noise[c] = v.signal[c] * lambda[c];
  }
  return out;
}

void scatter_variance(const PartVariance& v, const std::vector<int>& joints, const std::vector<double>& lambda,
                      const Matrix& u, const Vector& p, Index r0, MatrixRef latent, MatrixRef prior) {
  for (std::size_t c = 0; c < joints.size(); ++c) {
    const double s2 = v.signal[c];
    const Index l = v.factors.find(lambda[c]);
    latent.col(joints[c]).segment(r0, u.rows()) = s2 * u.col(l);
    prior.col(joints[c]).segment(r0, u.rows()) = s2 * p;
  }
}

json write_variance(const PartVariance& v, ArrayWriter& arrays) {
  json j;
  j["signal"] = arrays.add(Vector(Eigen::Map<const Vector>(v.signal.data(), static_cast<Index>(v.signal.size()))));
  const VarianceFactors& f = v.factors;
  if (f.empty()) return j;
  j["lambdas"] = f.lambdas;
  j["dim"] = f.factors.front().rows();
  j["prior"] = f.prior.size() > 0 ? json(arrays.add(pack_lower(f.prior))) : json(nullptr);
  j["factors"] = json::array();
  for (const Matrix& m : f.factors) j["factors"].push_back(arrays.add(pack_lower(m)));
  j["sparse"] = json::array();
  for (const SparseFactor& s : f.sparse) {
    j["sparse"].push_back({{"perm", arrays.add(to_doubles(s.perm))},
                           {"col_ptr", arrays.add(to_doubles(s.col_ptr))},
                           {"row", arrays.add(to_doubles(s.row))},
                           {"value", arrays.add(Vector(Eigen::Map<const Vector>(s.value.data(), s.nnz())))}});
  }
  return j;
}

PartVariance read_variance(const json& j, const std::string& field, const ArrayReader& arrays) {
  if (!j.is_object()) bad_field(field, "an object", j);
  only_keys(j, field, {"signal", "lambdas", "dim", "prior", "factors", "sparse"});
  PartVariance v;
  const Matrix signal = arrays.read(member(j, field, "signal"), field + ".signal");
  if (signal.cols() != 1 && signal.size() > 0) throw DataError(field + ".signal: expected an n x 1 array, got " + shape(signal));
  v.signal.assign(signal.data(), signal.data() + signal.size());
  if (!j.contains("lambdas")) {
    only_keys(j, field, {"signal"});
    return v;
  }
  VarianceFactors& f = v.factors;
  f.lambdas = get_numbers(member(j, field, "lambdas"), field + ".lambdas");
  const Index dim = get_int(member(j, field, "dim"), field + ".dim", 1, Index(1) << 26);
  const Index packed = dim * (dim + 1) / 2;
  if (const json& p = member(j, field, "prior"); !p.is_null()) {
    f.prior = unpack_lower(arrays.read_vector(p, field + ".prior", packed), dim);
  }
  const json& factors = member(j, field, "factors");
  if (!factors.is_array()) bad_field(field + ".factors", "an array", factors);
  for (std::size_t a = 0; a < factors.size(); ++a) {
    const std::string fa = field + ".factors[" + std::to_string(a) + "]";
    f.factors.push_back(unpack_lower(arrays.read_vector(factors[a], fa, packed), dim));
  }
  const json& sparse = member(j, field, "sparse");
  if (!sparse.is_array()) bad_field(field + ".sparse", "an array", sparse);
  for (std::size_t a = 0; a < sparse.size(); ++a) {
    const std::string fs = field + ".sparse[" + std::to_string(a) + "]";
    const json& s = sparse[a];
    if (!s.is_object()) bad_field(fs, "an object", s);
    only_keys(s, fs, {"perm", "col_ptr", "row", "value"});
    SparseFactor sf;
    sf.perm = to_indices(arrays.read(member(s, fs, "perm"), fs + ".perm"), fs + ".perm");
    sf.n = static_cast<Index>(sf.perm.size());
    sf.col_ptr = to_indices(arrays.read(member(s, fs, "col_ptr"), fs + ".col_ptr"), fs + ".col_ptr");
    sf.row = to_indices(arrays.read(member(s, fs, "row"), fs + ".row"), fs + ".row");
    const Matrix value = arrays.read(member(s, fs, "value"), fs + ".value");
    sf.value.assign(value.data(), value.data() + value.size());
    f.sparse.push_back(std::move(sf));
  }
  return v;
}

Matrix expansion_variance_of_columns(const VarianceFactors& f, Matrix& b, const Vector& k) {
  const auto L = static_cast<Index>(f.lambdas.size());
  Matrix u(b.cols(), L);
  Matrix w;
  if (f.prior.size() == 0) {
    for (Index l = 0; l < L; ++l) {
      w = b;
      solve_lower_in_place(f.factors[static_cast<std::size_t>(l)], w);
      u.col(l) = k - w.colwise().squaredNorm().transpose();
    }
    return u;
  }
  solve_lower_in_place(f.prior, b);  // b = L⁻¹k_m
  const Vector residual = k - b.colwise().squaredNorm().transpose();
  for (Index l = 0; l < L; ++l) {
    w = b;
    solve_lower_in_place(f.factors[static_cast<std::size_t>(l)], w);
    u.col(l) = residual + f.lambdas[static_cast<std::size_t>(l)] * w.colwise().squaredNorm().transpose();
  }
  return u;
}

void expansion_variance(const Kernel& kernel, const PointSet& centres, const PartVariance& v,
                        const std::vector<int>& joints, const std::vector<double>& lambda, const PointSet& test,
                        const TileOptions& tiles, MatrixRef latent, MatrixRef prior) {
  const Index m = centres.size();
  // About 32 MiB of kernel values per block (m × rows), at least 64 rows.
  const Index block = std::max<Index>(64, std::min<Index>(4096, (Index(1) << 22) / std::max<Index>(m, 1)));
  for_each_row_block(
      kernel, test, centres, block,
      [&](Index first, const MatrixCRef& kb) {
        Matrix b = kb.transpose();
        Vector k(kb.rows());
        for (Index i = 0; i < kb.rows(); ++i) k[i] = kernel.diagonal(test, first + i);
        const Matrix u = expansion_variance_of_columns(v.factors, b, k);
        scatter_variance(v, joints, lambda, u, k, first, latent, prior);
      },
      tiles);
}

void feature_variance(const PartVariance& v, const std::vector<int>& joints, const std::vector<double>& lambda,
                      const MatrixCRef& z, Index r0, MatrixRef latent, MatrixRef prior) {
  const VarianceFactors& f = v.factors;
  const auto L = static_cast<Index>(f.lambdas.size());
  Matrix u(z.rows(), L);
  Matrix w;
  for (Index l = 0; l < L; ++l) {
    w = z.transpose();
    solve_lower_in_place(f.factors[static_cast<std::size_t>(l)], w);
    u.col(l) = f.lambdas[static_cast<std::size_t>(l)] * w.colwise().squaredNorm().transpose();
  }
  const Vector p = z.rowwise().squaredNorm();
  scatter_variance(v, joints, lambda, u, p, r0, latent, prior);
}

// ---- the real-time predictor's copies ----

TriangularRows::TriangularRows(const Matrix& l) : m_(l.rows()) {
  offset_.resize(static_cast<std::size_t>(m_));
  inverse_diagonal_.resize(static_cast<std::size_t>(m_));
  diagonal_.resize(static_cast<std::size_t>(m_));
  Index total = 0;
  for (Index i = 0; i < m_; ++i) {
    offset_[static_cast<std::size_t>(i)] = total;
    total += round_up(i, kPredictorPad);
  }
  values_.assign(static_cast<std::size_t>(total), 0.0);
  for (Index i = 0; i < m_; ++i) {
    double* row = values_.data() + offset_[static_cast<std::size_t>(i)];
    for (Index j = 0; j < i; ++j) row[j] = l(i, j);
    diagonal_[static_cast<std::size_t>(i)] = l(i, i);
    inverse_diagonal_[static_cast<std::size_t>(i)] = 1.0 / l(i, i);
  }
}

double TriangularRows::solve(const double* b, double* y) const noexcept {
  std::fill(y, y + padded(), 0.0);
  double sum = 0.0;
  for (Index i = 0; i < m_; ++i) {
    const double s = b[i] - simd_dot(values_.data() + offset_[static_cast<std::size_t>(i)], y, round_up(i, kPredictorPad));
    const double yi = s * inverse_diagonal_[static_cast<std::size_t>(i)];
    y[i] = yi;
    sum += yi * yi;
  }
  return sum;
}

void TriangularRows::transpose_times(const double* h, double* out) const noexcept {
  std::fill(out, out + m_, 0.0);
  for (Index i = 0; i < m_; ++i) {
    const double* row = values_.data() + offset_[static_cast<std::size_t>(i)];
    const double hi = h[i];
    for (Index j = 0; j < i; ++j) out[j] += row[j] * hi;
    out[i] += diagonal_[static_cast<std::size_t>(i)] * hi;
  }
}

PredictorVariance::PredictorVariance(const PartVariance& v, const std::vector<int>& part_joints,
                                     const std::vector<double>& lambda, Index padded)
    : joints(part_joints) {
  available = has_variance(v, lambda);
  if (!available) return;
  lambdas = v.factors.lambdas;
  for (const Matrix& f : v.factors.factors) factors.emplace_back(f);
  if (v.factors.prior.size() > 0) prior = TriangularRows(v.factors.prior);
  signal = v.signal;
  for (double l : lambda) index.push_back(v.factors.find(l));
  Index len = padded;
  for (const TriangularRows& f : factors) len = std::max(len, f.padded());
  work = Vector::Zero(len);
  work2 = Vector::Zero(len);
  u = Vector::Zero(static_cast<Index>(lambdas.size()));
}

void PredictorVariance::scatter(const double* values, double p, double* latent, double* prior_out) const noexcept {
  for (std::size_t c = 0; c < joints.size(); ++c) {
    latent[joints[c]] = signal[c] * values[index[c]];
    prior_out[joints[c]] = signal[c] * p;
  }
}

std::size_t PredictorVariance::memory_bytes() const noexcept {
  std::size_t b = prior.memory_bytes() + static_cast<std::size_t>(work.size() + work2.size()) * sizeof(double);
  for (const TriangularRows& f : factors) b += f.memory_bytes();
  return b;
}

}  // namespace dynkern::detail
