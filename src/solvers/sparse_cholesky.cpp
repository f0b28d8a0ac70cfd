#include "solvers/sparse_cholesky.hpp"

#include <cholmod.h>

#include <algorithm>
#include <limits>
#include <new>
#include <string>
#include <utility>

namespace dynkern::detail {

namespace {

// Columns per block of a multi-column solve: a fixed partition, so each
// column's result does not depend on the thread count.
constexpr Index kSolveBlock = 16;

void start(cholmod_common& c) {
  cholmod_l_start(&c);
  c.print = 0;        // the library never prints (CHOLMOD reports through c.status)
  c.final_ll = 1;  // simplicial factors as L·Lᵀ too (a non-positive pivot fails)
}

// A CHOLMOD view of the matrix (no copy; CHOLMOD does not modify its input).
cholmod_sparse view(const SparseSymmetric& a) {
  cholmod_sparse s{};
  s.nrow = static_cast<std::size_t>(a.n);
  s.ncol = static_cast<std::size_t>(a.n);
  s.nzmax = a.row.size();
  s.p = const_cast<std::int64_t*>(a.col_ptr.data());
  s.i = const_cast<std::int64_t*>(a.row.data());
  s.x = const_cast<double*>(a.value.data());
  s.stype = 1;  // upper triangle stored
  s.itype = CHOLMOD_LONG;
  s.xtype = CHOLMOD_REAL;
  s.dtype = CHOLMOD_DOUBLE;
  s.sorted = 1;
  s.packed = 1;
  return s;
}

}  // namespace

struct SparseCholesky::Impl {
  cholmod_common common{};
  cholmod_factor* factor = nullptr;
  double lnz = 0.0;
  double flops = 0.0;
  bool factorized = false;
  Impl() { start(common); }
  ~Impl() {
    if (factor != nullptr) cholmod_l_free_factor(&factor, &common);
    cholmod_l_finish(&common);
  }
};

void SparseSymmetric::add_times(const MatrixCRef& x, MatrixRef y) const {
  if (x.rows() != n || y.rows() != n || x.cols() != y.cols()) {
    throw_invalid("sparse product sizes", "x and y with n = " + std::to_string(n) + " rows and equal columns",
                  std::to_string(x.rows()) + " x " + std::to_string(x.cols()) + " and " + std::to_string(y.rows()) +
                      " x " + std::to_string(y.cols()));
  }
  for (Index j = 0; j < n; ++j) {
    for (std::int64_t p = col_ptr[static_cast<std::size_t>(j)]; p < col_ptr[static_cast<std::size_t>(j) + 1]; ++p) {
      const Index i = row[static_cast<std::size_t>(p)];
      const double v = value[static_cast<std::size_t>(p)];
      y.row(i) += v * x.row(j);
      if (i != j) y.row(j) += v * x.row(i);
    }
  }
}

SparseSymmetric principal_submatrix(const SparseSymmetric& a, const std::vector<Index>& rows) {
  std::vector<std::int64_t> map(static_cast<std::size_t>(a.n), -1);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Index r = rows[k];
    if (r < 0 || r >= a.n || (k > 0 && r <= rows[k - 1])) {
      throw_invalid("submatrix rows", "ascending distinct indices in [0, " + std::to_string(a.n) + ")", std::to_string(r));
    }
    map[static_cast<std::size_t>(r)] = static_cast<std::int64_t>(k);
  }
  SparseSymmetric s;
  s.n = static_cast<Index>(rows.size());
  s.col_ptr.assign(rows.size() + 1, 0);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto j = static_cast<std::size_t>(rows[k]);
    for (std::int64_t p = a.col_ptr[j]; p < a.col_ptr[j + 1]; ++p) {
      const std::int64_t i = map[static_cast<std::size_t>(a.row[static_cast<std::size_t>(p)])];
      if (i >= 0) {
        s.row.push_back(i);
        s.value.push_back(a.value[static_cast<std::size_t>(p)]);
      }
    }
    s.col_ptr[k + 1] = static_cast<std::int64_t>(s.row.size());
  }
  return s;
}

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {}

SparseCholesky::~SparseCholesky() = default;

Status SparseCholesky::analyse(const SparseSymmetric& a, SparseFactorization mode, const std::vector<std::int64_t>* perm,
                               std::string* message) {
  if (static_cast<Index>(a.col_ptr.size()) != a.n + 1 || a.row.size() != a.value.size()) {
    throw_invalid("sparse matrix", "n + 1 column offsets and one value per row index", "inconsistent arrays");
  }
  if (perm != nullptr && static_cast<Index>(perm->size()) != a.n) {
    throw_invalid("permutation", std::to_string(a.n) + " entries", std::to_string(perm->size()));
  }
  cholmod_common& c = impl_->common;
  if (impl_->factor != nullptr) cholmod_l_free_factor(&impl_->factor, &c);
  impl_->factorized = false;
  c.supernodal = mode == SparseFactorization::Simplicial   ? CHOLMOD_SIMPLICIAL
                 : mode == SparseFactorization::Supernodal ? CHOLMOD_SUPERNODAL
                                                           : CHOLMOD_AUTO;
  if (perm != nullptr) {
    c.nmethods = 1;
    c.method[0].ordering = CHOLMOD_GIVEN;
  } else {
    c.nmethods = 0;  // CHOLMOD's default: AMD, then METIS if AMD's fill is poor
  }
  cholmod_sparse s = view(a);
  SuiteSparse_long* p = perm != nullptr ? const_cast<SuiteSparse_long*>(reinterpret_cast<const SuiteSparse_long*>(perm->data())) : nullptr;
  static_assert(sizeof(SuiteSparse_long) == sizeof(std::int64_t), "CHOLMOD's long indices are 64-bit");
  impl_->factor = cholmod_l_analyze_p(&s, p, nullptr, 0, &c);
  if (impl_->factor == nullptr || c.status < CHOLMOD_OK) {
    if (message != nullptr) {
      *message = c.status == CHOLMOD_OUT_OF_MEMORY ? "CHOLMOD ran out of memory in the symbolic analysis"
                                                   : "CHOLMOD's symbolic analysis failed (status " +
                                                         std::to_string(c.status) + ")";
    }
    if (impl_->factor != nullptr) cholmod_l_free_factor(&impl_->factor, &c);
    return Status::NumericalIssue;
  }
  impl_->lnz = c.lnz;
  impl_->flops = c.fl;
  return Status::Successful;
}

double SparseCholesky::factor_nnz() const { return impl_->lnz; }

double SparseCholesky::factor_flops() const { return impl_->flops; }

double SparseCholesky::factor_values() const {
  const cholmod_factor* l = impl_->factor;
  if (l == nullptr) return 0.0;
  if (l->is_super) return static_cast<double>(l->xsize);
  return impl_->lnz;
}

bool SparseCholesky::supernodal() const { return impl_->factor != nullptr && impl_->factor->is_super; }

std::string SparseCholesky::ordering() const {
  if (impl_->factor == nullptr) return "none";
  switch (impl_->factor->ordering) {
    case CHOLMOD_NATURAL: return "natural";
    case CHOLMOD_GIVEN: return "given";
    case CHOLMOD_AMD: return "amd";
    case CHOLMOD_METIS: return "metis";
    case CHOLMOD_NESDIS: return "nesdis";
    case CHOLMOD_COLAMD: return "colamd";
    case CHOLMOD_POSTORDERED: return "postordered";
    default: return "other";
  }
}

std::vector<std::int64_t> SparseCholesky::permutation() const {
  const cholmod_factor* l = impl_->factor;
  if (l == nullptr) return {};
  const auto* perm = static_cast<const std::int64_t*>(l->Perm);
  return std::vector<std::int64_t>(perm, perm + l->n);
}

Status SparseCholesky::factorize(const SparseSymmetric& a, double shift, std::string* message) {
  if (impl_->factor == nullptr) throw_invalid("sparse Cholesky", "a symbolic analysis first", "none");
  if (static_cast<std::size_t>(a.n) != impl_->factor->n) {
    throw_invalid("sparse matrix size", std::to_string(impl_->factor->n) + " (the analysed one)", std::to_string(a.n));
  }
  cholmod_common& c = impl_->common;
  cholmod_sparse s = view(a);
  double beta[2] = {shift, 0.0};
  impl_->factorized = false;
  {
    const SingleThreadedBlas one_thread;
    cholmod_l_factorize_p(&s, beta, nullptr, 0, impl_->factor, &c);
  }
  if (c.status == CHOLMOD_NOT_POSDEF || (c.status >= CHOLMOD_OK && impl_->factor->minor < impl_->factor->n)) {
    if (message != nullptr) {
      *message = "the sparse residual plus lambda*I is not positive definite (lambda = " + format_value(shift) +
                 ", pivot " + std::to_string(impl_->factor->minor) + "): increase lambda";
    }
    return Status::NotPositiveDefinite;
  }
  if (c.status < CHOLMOD_OK) {
    if (message != nullptr) {
      *message = c.status == CHOLMOD_OUT_OF_MEMORY ? "CHOLMOD ran out of memory in the numeric factorization"
                                                   : "CHOLMOD's numeric factorization failed (status " +
                                                         std::to_string(c.status) + ")";
    }
    return Status::NumericalIssue;
  }
  impl_->factorized = true;
  return Status::Successful;
}

bool SparseCholesky::solve_block_in_place(MatrixRef x) const {
  if (!impl_->factorized) throw_invalid("sparse Cholesky solve", "a successful factorization first", "none");
  const Index n = static_cast<Index>(impl_->factor->n);
  if (x.rows() != n) throw_invalid("right-hand side rows", std::to_string(n), std::to_string(x.rows()));
  if (x.cols() == 0 || n == 0) return true;
  cholmod_common c{};
  start(c);
  cholmod_dense rhs{};
  rhs.nrow = static_cast<std::size_t>(n);
  rhs.ncol = static_cast<std::size_t>(x.cols());
  rhs.d = static_cast<std::size_t>(x.outerStride());
  rhs.nzmax = rhs.d * rhs.ncol;
  rhs.x = x.data();
  rhs.xtype = CHOLMOD_REAL;
  rhs.dtype = CHOLMOD_DOUBLE;
  // CHOLMOD reads the factor and writes only its own workspace and result.
  cholmod_dense* sol = cholmod_l_solve(CHOLMOD_A, impl_->factor, &rhs, &c);
  const bool ok = sol != nullptr;
  if (ok) {
    const auto* v = static_cast<const double*>(sol->x);
    const auto ld = static_cast<Index>(sol->d);
    for (Index j = 0; j < x.cols(); ++j) std::copy(v + j * ld, v + j * ld + n, x.data() + j * x.outerStride());
    cholmod_l_free_dense(&sol, &c);
  }
  cholmod_l_finish(&c);
  return ok;
}

void SparseCholesky::solve_in_place(MatrixRef x) const {
  if (!impl_->factorized) throw_invalid("sparse Cholesky solve", "a successful factorization first", "none");
  const auto n = static_cast<Index>(impl_->factor->n);
  if (x.rows() != n) throw_invalid("right-hand side rows", std::to_string(n), std::to_string(x.rows()));
  const Index k = x.cols();
  const Index blocks = (k + kSolveBlock - 1) / kSolveBlock;
  const SingleThreadedBlas one_thread;
  bool failed = false;
#pragma omp parallel for schedule(dynamic, 1) if (blocks > 1)
  for (Index b = 0; b < blocks; ++b) {
    const Index c0 = b * kSolveBlock;
    if (!solve_block_in_place(x.middleCols(c0, std::min(kSolveBlock, k - c0)))) {
#pragma omp atomic write
      failed = true;
    }
  }
  if (failed) x.setConstant(std::numeric_limits<double>::quiet_NaN());
}

SparseFactor SparseCholesky::export_factor() const {
  if (!impl_->factorized) throw_invalid("sparse Cholesky factor", "a successful factorization first", "none");
  cholmod_common& c = impl_->common;
  cholmod_factor* l = cholmod_l_copy_factor(impl_->factor, &c);
  // Simplicial, L·Lᵀ (not L·D·Lᵀ), packed, monotonic.
  if (l == nullptr || !cholmod_l_change_factor(CHOLMOD_REAL, 1, 0, 1, 1, l, &c)) {
    if (l != nullptr) cholmod_l_free_factor(&l, &c);
    throw std::bad_alloc();
  }
  SparseFactor f;
  f.n = static_cast<Index>(l->n);
  const auto* perm = static_cast<const std::int64_t*>(l->Perm);
  const auto* p = static_cast<const std::int64_t*>(l->p);
  const auto* nz = static_cast<const std::int64_t*>(l->nz);
  const auto* rows = static_cast<const std::int64_t*>(l->i);
  const auto* x = static_cast<const double*>(l->x);
  f.perm.assign(perm, perm + f.n);
  f.col_ptr.assign(static_cast<std::size_t>(f.n) + 1, 0);
  std::vector<std::pair<std::int64_t, double>> column;
  for (Index j = 0; j < f.n; ++j) {
    // The diagonal first (CHOLMOD stores it first), then the rows ascending.
    column.clear();
    for (std::int64_t q = p[j]; q < p[j] + nz[j]; ++q) column.emplace_back(rows[q], x[q]);
    std::sort(column.begin(), column.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [r, v] : column) {
      f.row.push_back(r);
      f.value.push_back(v);
    }
    f.col_ptr[static_cast<std::size_t>(j) + 1] = static_cast<std::int64_t>(f.row.size());
  }
  cholmod_l_free_factor(&l, &c);
  return f;
}

double SparseCholesky::peak_bytes() const { return static_cast<double>(impl_->common.memory_usage); }

}  // namespace dynkern::detail
