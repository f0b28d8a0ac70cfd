#pragma once
// The generic tile engine (private): templates over any type with the kernel
// concept `tile(a, i0, i1, b, j0, j1, out, ld)`. Instantiated in gram.cpp
// for the concrete kernels through `Kernel::visit`.

#include <algorithm>
#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/kernels/point_set.hpp"

namespace dynkern::engine {

inline Index blocks(Index n, Index t) { return (n + t - 1) / t; }

/// Copies the strict lower triangle onto the upper one, blockwise for cache.
inline void mirror_lower(MatrixRef out, Index t) {
  const Index n = out.rows();
  const Index nb = blocks(n, t);
#pragma omp parallel for schedule(dynamic, 1)
  for (Index bj = 0; bj < nb; ++bj) {
    const Index c0 = bj * t;
    const Index c1 = std::min(n, c0 + t);
    for (Index bi = 0; bi <= bj; ++bi) {
      const Index r0 = bi * t;
      const Index r1 = std::min(n, r0 + t);
      for (Index c = c0; c < c1; ++c) {
        for (Index r = r0; r < std::min(r1, c); ++r) out(r, c) = out(c, r);
      }
    }
  }
}

template <class K>
void gram_symmetric(const K& k, const PointSet& x, MatrixRef out, bool fill_upper, Index t) {
  const Index n = x.size();
  const Index nb = blocks(n, t);
  const Index ld = out.outerStride();
  const Index tiles = nb * (nb + 1) / 2;
#pragma omp parallel for schedule(dynamic, 1)
  for (Index q = 0; q < tiles; ++q) {
    // q enumerates (bi, bj), bj <= bi, row by row of tiles.
    Index bi = 0;
    while ((bi + 1) * (bi + 2) / 2 <= q) ++bi;
    const Index bj = q - bi * (bi + 1) / 2;
    const Index r0 = bi * t;
    const Index c0 = bj * t;
    k.tile(x, r0, std::min(n, r0 + t), x, c0, std::min(n, c0 + t), out.data() + r0 + c0 * ld, ld);
  }
  if (fill_upper) mirror_lower(out, t);
}

template <class K>
void gram_cross(const K& k, const PointSet& x, const PointSet& y, MatrixRef out, Index t) {
  const Index nx = x.size();
  const Index ny = y.size();
  const Index bx = blocks(nx, t);
  const Index by = blocks(ny, t);
  const Index ld = out.outerStride();
#pragma omp parallel for schedule(dynamic, 1)
  for (Index q = 0; q < bx * by; ++q) {
    const Index r0 = (q % bx) * t;
    const Index c0 = (q / bx) * t;
    k.tile(x, r0, std::min(nx, r0 + t), y, c0, std::min(ny, c0 + t), out.data() + r0 + c0 * ld, ld);
  }
}

template <class K>
void gram_times(const K& k, const PointSet& x, const PointSet& y, const MatrixCRef& v, MatrixRef out, Index t) {
  const Index nx = x.size();
  const Index ny = y.size();
  const Index bx = blocks(nx, t);
  const Index by = blocks(ny, t);
#pragma omp parallel
  {
    Matrix tile(t, t);
#pragma omp for schedule(dynamic, 1)
    for (Index bi = 0; bi < bx; ++bi) {
      const Index r0 = bi * t;
      const Index rows = std::min(nx, r0 + t) - r0;
      auto acc = out.middleRows(r0, rows);
      acc.setZero();
      for (Index bj = 0; bj < by; ++bj) {
        const Index c0 = bj * t;
        const Index cols = std::min(ny, c0 + t) - c0;
        k.tile(x, r0, r0 + rows, y, c0, c0 + cols, tile.data(), tile.rows());
        acc.noalias() += tile.topLeftCorner(rows, cols) * v.middleRows(c0, cols);
      }
    }
  }
}

}  // namespace dynkern::engine
