#pragma once
/// \file
/// The tile engine: every kernel matrix in dynkern is computed here, in square
/// tiles, in parallel over tiles (OpenMP). Each tile is computed by the kernel's
/// own vectorised `tile` routine from per-sample features prepared once, so the
/// result does not depend on the number of threads (bit for bit); a kernel
/// entry does not even depend on the tile size (products K·V do, through the
/// grouping of their sums). Calls with fewer than 262144 entries run on the
/// calling thread (an OpenMP fork-join can cost more than their work). See
/// docs/kernels.md.
///
/// All functions throw `InvalidArgument` if a point set does not have the
/// kernel's feature width (was not prepared by a kernel of this kind and
/// joint selection), if an output or V has the wrong shape, or if the options
/// are invalid.

#include <functional>

#include "dynkern/core/types.hpp"
#include "dynkern/kernels/kernel.hpp"

namespace dynkern {

/// Blocking of kernel matrices.
struct TileOptions {
  /// Rows and columns of a square tile. A tile's features (2·t·d doubles) stay
  /// in L1/L2 cache and its t × t entries in L2 while the symmetric Gram
  /// mirrors them; larger tiles amortise scheduling. Tunable; results do not
  /// depend on it except for the summation grouping of `gram_times`. The
  /// default was chosen with BM_Kernels_TileSize (docs/performance.md).
  Index tile_size = 128;
  /// Throws `InvalidArgument` unless `tile_size >= 1`.
  void validate() const;
};

/// K(X, X) (n × n). Only the lower-triangle tiles are computed (n(n+1)/2
/// entries' work, plus half a diagonal tile per tile row); each is mirrored onto
/// the upper triangle right after it is computed, so the result is exactly
/// symmetric. O(n²·d).
Matrix gram_symmetric(const Kernel& kernel, const PointSet& x, const TileOptions& options = {});

/// As `gram_symmetric`, into `out` (n × n). With `fill_upper = false` only the
/// lower triangle (diagonal included) is written, which is all a Cholesky
/// factorization reads.
void gram_symmetric_into(const Kernel& kernel, const PointSet& x, MatrixRef out, bool fill_upper = true,
                         const TileOptions& options = {});

/// K(X, Y) (n_x × n_y). O(n_x·n_y·d).
Matrix gram_cross(const Kernel& kernel, const PointSet& x, const PointSet& y, const TileOptions& options = {});

/// As `gram_cross`, into `out` (n_x × n_y).
void gram_cross_into(const Kernel& kernel, const PointSet& x, const PointSet& y, MatrixRef out,
                     const TileOptions& options = {});

/// K(X, Y)·V (n_x × V.cols(); V is n_y × c) without storing K: for each block
/// of t rows, the products of its t × t kernel tiles with V's matching rows
/// are summed in ascending column-tile order (a fixed order, so the result is
/// bitwise the same at any thread count; it depends on the tile size through
/// that grouping). Parallel over row blocks, or over column tiles when X has
/// a single row block. Memory O(threads·t·(t + c) + n_x·c), plus
/// O(n_x·c·n_y/t) when X has a single row block. O(n_x·n_y·(d + c)) time.
Matrix gram_times(const Kernel& kernel, const PointSet& x, const PointSet& y, const MatrixCRef& v,
                  const TileOptions& options = {});

/// As `gram_times`, into `out` (n_x × c; overwritten). Repeated calls on the
/// same thread reuse its scratch memory (the real-time prediction path).
void gram_times_into(const Kernel& kernel, const PointSet& x, const PointSet& y, const MatrixCRef& v,
                     MatrixRef out, const TileOptions& options = {});

/// Streams K(X, Y) by blocks of `block_rows` rows of X: for each block, the
/// block (rows × n_y) is computed in parallel over tiles and handed to
/// `consume(first_row, block)`, in ascending row order, on the calling
/// thread. Memory O(block_rows·n_y): the whole n_x × n_y matrix never exists.
/// The blocks hold the same bits as the rows of `gram_cross(kernel, x, y)`.
/// `block` views an internal buffer: it is valid only during the call.
void for_each_row_block(const Kernel& kernel, const PointSet& x, const PointSet& y, Index block_rows,
                        const std::function<void(Index first_row, const MatrixCRef& block)>& consume,
                        const TileOptions& options = {});

}  // namespace dynkern
