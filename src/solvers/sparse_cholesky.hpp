#pragma once
// Private wrapper of SuiteSparse CHOLMOD for the sparse + low-rank solver:
// the lower triangle of a symmetric sparse matrix in compressed columns, and
// its Cholesky factorization (one symbolic analysis, numeric factorizations of
// A + shift·I for many shifts, multi-column solves). No SuiteSparse header is
// included here: CHOLMOD stays inside sparse_cholesky.cpp.
//
// Determinism: CHOLMOD's supernodal factorization and solves call dpotrf,
// dtrsm, dsyrk and dgemm, and OpenBLAS's dpotrf/dtrsm are not bitwise
// reproducible across its thread counts. Every CHOLMOD call therefore runs
// with OpenBLAS at one thread (restored afterwards); multi-column solves are
// split into fixed blocks of columns solved in parallel by OpenMP threads, each
// with its own CHOLMOD workspace. Results are bitwise identical at every
// thread count. docs/sparse-lowrank.md ("Numerics") discusses the cost.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/types.hpp"
#include "dynkern/solvers/sparse_lowrank.hpp"
#include "dynkern/solvers/variance.hpp"
#include "solvers/blas.hpp"

namespace dynkern::detail {

/// The upper triangle (diagonal included) of a symmetric n × n sparse matrix
/// in compressed sparse columns — equivalently the lower triangle in
/// compressed rows: column j's rows (ascending, all ≤ j, the diagonal last)
/// are row[col_ptr[j] .. col_ptr[j+1]). (CHOLMOD's supernodal factorization
/// reads the upper triangle with one transpose, the lower with two.)
struct SparseSymmetric {
  Index n = 0;
  std::vector<std::int64_t> col_ptr;  ///< n + 1 offsets
  std::vector<std::int64_t> row;      ///< row indices
  std::vector<double> value;          ///< entries

  /// Stored entries (the upper triangle's).
  Index nnz() const { return static_cast<Index>(row.size()); }
  /// Bytes of the three arrays.
  double bytes() const {
    return 8.0 * static_cast<double>(col_ptr.size()) + 16.0 * static_cast<double>(row.size());
  }
  /// y += A·x for the full symmetric A (both triangles), x and y n × k.
  void add_times(const MatrixCRef& x, MatrixRef y) const;
};

/// The principal submatrix A(rows, rows) (`rows` ascending): same layout,
/// indices renumbered 0 … rows.size() − 1. O(nnz + n).
SparseSymmetric principal_submatrix(const SparseSymmetric& a, const std::vector<Index>& rows);

/// Runs a scope with OpenBLAS at one thread (CHOLMOD's dpotrf/dtrsm calls
/// are then reproducible) and restores the previous setting on exit. Create
/// it on the calling thread, outside parallel regions.
class SingleThreadedBlas : public blas::BlasThreads {
 public:
  SingleThreadedBlas() : BlasThreads(1) {}
};

/// Cholesky factorization P(A + shift·I)Pᵀ = L·Lᵀ by CHOLMOD.
class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /// Symbolic analysis of the pattern of `a`: the fill-reducing ordering
  /// (CHOLMOD's default: AMD, and METIS when AMD's fill is poor), or the
  /// given permutation `perm` (n entries) when not null, then the elimination
  /// tree and the column counts. Replaces any earlier analysis.
  Status analyse(const SparseSymmetric& a, SparseFactorization mode, const std::vector<std::int64_t>* perm, std::string* message);

  /// Entries of L predicted by the analysis (CHOLMOD's lnz, without the
  /// explicit zeros of supernodal amalgamation).
  double factor_nnz() const;
  /// Flops of the numeric factorization (CHOLMOD's fl).
  double factor_flops() const;
  /// Doubles the numeric factor stores (supernodal: with amalgamation zeros).
  double factor_values() const;
  /// True when the analysis chose a supernodal factor.
  bool supernodal() const;
  /// The ordering used: "given", "amd", "metis", "nesdis", "natural", ...
  std::string ordering() const;
  /// The fill-reducing permutation P (row i of P·A is row perm[i] of A).
  std::vector<std::int64_t> permutation() const;

  /// Numeric factorization of `a` + shift·I (`a` with the analysed pattern).
  /// `Status::NotPositiveDefinite` when a pivot is not positive. Reuses the
  /// symbolic analysis.
  Status factorize(const SparseSymmetric& a, double shift, std::string* message);

  /// X ← (A + shift·I)⁻¹·X for the n × k columns of X (after a successful
  /// `factorize`), in fixed blocks of 16 columns solved in parallel (OpenBLAS
  /// at one thread). Non-finite results are returned as such (NaN when
  /// CHOLMOD fails).
  void solve_in_place(MatrixRef x) const;

  /// The same on the calling thread only, for use inside a parallel region
  /// (thread-safe: each call has its own CHOLMOD workspace). The caller holds
  /// a `SingleThreadedBlas`. Returns false when CHOLMOD fails.
  bool solve_block_in_place(MatrixRef x) const;

  /// The current numeric factor (after a successful `factorize`) as a
  /// simplicial L·Lᵀ in compressed columns with its permutation (a copy;
  /// the factor itself is unchanged). O(nnz(L)) memory and time.
  SparseFactor export_factor() const;

  /// Peak bytes CHOLMOD allocated for the analysis and the factorizations.
  double peak_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dynkern::detail
