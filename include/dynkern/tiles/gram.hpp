#pragma once
/// \file
/// The tile engine: every kernel matrix in dynkern is computed here, in square
/// tiles, in parallel over tiles (OpenMP). Each tile is computed by the kernel's
/// own vectorised `tile` routine from per-sample features prepared once, so the
/// result does not depend on the number of threads (bit for bit).

#include <functional>

#include "dynkern/core/types.hpp"
#include "dynkern/kernels/kernel.hpp"

namespace dynkern {

/// Blocking of kernel matrices.
struct TileOptions {
  /// Rows and columns of a square tile. Small enough that a tile's features
  /// stay in L1/L2 cache; large enough to amortise scheduling. Tunable; the
  /// default was chosen by bench/bench_tiles (docs/performance.md).
  Index tile_size = 128;
  /// Throws `InvalidArgument` unless `tile_size >= 1`.
  void validate() const;
};

/// K(X, X) (n × n). Only the lower-triangle tiles are computed; the upper
/// triangle is mirrored from them, so the result is exactly symmetric.
Matrix gram_symmetric(const Kernel& kernel, const PointSet& x, const TileOptions& options = {});

/// As `gram_symmetric`, into `out` (n × n). With `fill_upper = false` only the
/// lower triangle (diagonal included) is written, which is all a Cholesky
/// factorization reads.
void gram_symmetric_into(const Kernel& kernel, const PointSet& x, MatrixRef out, bool fill_upper = true,
                         const TileOptions& options = {});

/// K(X, Y) (n_x × n_y).
Matrix gram_cross(const Kernel& kernel, const PointSet& x, const PointSet& y, const TileOptions& options = {});

/// As `gram_cross`, into `out` (n_x × n_y).
void gram_cross_into(const Kernel& kernel, const PointSet& x, const PointSet& y, MatrixRef out,
                     const TileOptions& options = {});

/// K(X, Y)·V (n_x × V.cols()) without storing K: each thread owns a block of
/// rows and sums over column tiles in a fixed order. Memory O(tile² + n_x·c).
Matrix gram_times(const Kernel& kernel, const PointSet& x, const PointSet& y, const MatrixCRef& v,
                  const TileOptions& options = {});

/// Streams K(X, Y) by blocks of `block_rows` rows of X: for each block, the
/// block (rows × n_y) is computed in parallel over tiles and handed to
/// `consume(first_row, block)`, in ascending row order, on the calling
/// thread. Memory O(block_rows·n_y): the whole n_x × n_y matrix never exists.
void for_each_row_block(const Kernel& kernel, const PointSet& x, const PointSet& y, Index block_rows,
                        const std::function<void(Index first_row, const MatrixCRef& block)>& consume,
                        const TileOptions& options = {});

}  // namespace dynkern
