#pragma once
// dynkern's tiled Cholesky factorization and blocked triangular solves
// (private: the public entry points are in dynkern/solvers/cholesky.hpp).
// Exposed here with explicit block sizes so that tests can exercise many
// partial tiles on small matrices and the benchmark can sweep block sizes.
//
// Every routine partitions its work into blocks whose sizes depend only on the
// problem size, never on the thread count; each block is computed by one
// thread with single-threaded Eigen kernels, and the updates of a block are
// applied in a fixed order. Results are therefore bitwise identical at every
// thread count. No BLAS is called: OpenBLAS's own threads and OpenMP's
// threads spin-wait for each other when they alternate (measured:
// docs/performance.md), and Eigen's AVX-512 kernels are faster per core here
// than OpenBLAS's AVX2 (Haswell) kernels.

#include "dynkern/core/types.hpp"

namespace dynkern::cholesky_detail {

/// Tile size of the tiled factorization for an n × n matrix (a function of n
/// only, so the result is the same at every thread count).
Index default_factor_tile(Index n);

/// Right-looking tiled Cholesky of the lower triangle of the n × n
/// column-major matrix at `a` (leading dimension `lda`), tiles of `tile` rows:
/// for each tile column k, factor the diagonal tile (Eigen's blocked LLT),
/// solve the tiles below it, then update the trailing tiles (Eigen gemm /
/// lower-triangular rank-k update). Tiles run as OpenMP tasks whose
/// dependencies fix the order of the updates of every tile. Reads and writes
/// only the lower triangle. Returns the first column whose pivot is not
/// positive or not finite, or −1; after a failure later tiles are skipped.
Index factor_tiled(double* a, Index n, Index lda, Index tile);

/// Eigen's blocked LLT (single-threaded) on the lower triangle; returns the
/// first column whose pivot is not positive or not finite, or −1.
Index factor_eigen(double* a, Index n, Index lda);

/// Block sizes of the triangular solves.
struct SolveBlocking {
  /// Rows of L in one row block.
  Index rows = 512;
  /// Right-hand-side columns in one column chunk.
  Index cols = 256;
};

/// Blocking used by `cholesky_solve_in_place` for n × n L and k right-hand
/// sides (a function of n and k only).
SolveBlocking default_solve_blocking(Index n, Index k);

/// Solves L·X = B in place (B n × k, leading dimension ldb), L lower n × n.
/// Right-looking by row blocks: solve the diagonal block, then update every
/// (row block, column chunk) below it in parallel. Reads only the lower
/// triangle of L.
void solve_lower(const double* l, Index n, Index ldl, double* b, Index k, Index ldb, SolveBlocking blocking);

/// Solves Lᵀ·X = B in place, same blocking and guarantees as `solve_lower`.
void solve_lower_transpose(const double* l, Index n, Index ldl, double* b, Index k, Index ldb,
                           SolveBlocking blocking);

}  // namespace dynkern::cholesky_detail
