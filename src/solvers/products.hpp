#pragma once
// Matrix products that are bitwise identical at every thread count: the result
// is split into fixed chunks of rows (or, for the symmetric update, panels of
// columns), each computed by single-threaded Eigen code. (OpenBLAS dgemm with a thin output, m x 7 say, is not bitwise
// reproducible across thread counts on this machine.)

#include "dynkern/core/types.hpp"

namespace dynkern::detail {

/// Rows per task of the triangular solve and of the row-partitioned products:
/// a fixed partition, so every row is computed by the same single-threaded
/// Eigen code whatever the thread count. (OpenBLAS dgemm with a thin output,
/// and dtrsm, are not bitwise reproducible across thread counts here.)
inline constexpr Index kRowChunk = 512;

/// C += α·A·B (C r × k, A r × p, B p × k), parallel over fixed chunks of rows.
void add_product_nn(MatrixRef c, const MatrixCRef& a, const MatrixCRef& b, double alpha);

/// C += α·A·Bᵀ (C r × k, A r × p, B k × p), parallel over fixed chunks of rows.
void add_product_nt(MatrixRef c, const MatrixCRef& a, const MatrixCRef& b, double alpha);

/// C += Aᵀ·B (C p × k, A r × p, B r × k), parallel over fixed chunks of C's rows.
void add_product_tn(MatrixRef c, const MatrixCRef& a, const MatrixCRef& b);

/// The lower triangle of G (p × p) += Zᵀ·Z (Z r × p): a symmetric rank-r
/// update, parallel over fixed panels of G's columns (32–256 wide, depending
/// on p only; the diagonal block of a panel by Eigen's rankUpdate, the rows
/// below it by an Eigen product). The strict upper triangle of G is not
/// written. Used instead of OpenBLAS dsyrk: on this machine (Eigen built with
/// -march=native, AVX-512, against OpenBLAS held to AVX2 by
/// OPENBLAS_CORETYPE=Haswell) it is faster, and no OpenBLAS threads compete
/// with the OpenMP ones (docs/performance.md, "Low-rank solvers"). With
/// DYNKERN_NATIVE=OFF Eigen's kernels are SSE2 and slower than dsyrk.
void add_gram_tn(MatrixRef g, const MatrixCRef& z);

}  // namespace dynkern::detail
