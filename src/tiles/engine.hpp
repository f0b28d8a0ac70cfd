#pragma once
// The generic tile engine (private): templates over any type with the kernel
// concept `tile(a, i0, i1, b, j0, j1, out, ld)`, instantiated in gram.cpp for
// the concrete kernels through `Kernel::visit`, so the per-entry code is
// inlined per kernel.
//
// Determinism: work is cut into tiles of a fixed size (TileOptions), each
// tile is computed by one thread with code that does not depend on the
// thread, and every sum across tiles runs in a fixed order. Results are
// therefore bitwise identical at any thread count. A kernel entry's bits do
// not even depend on the tile size (see src/kernels/simd.hpp); products
// K·V do, through the grouping of their sums.

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "dynkern/core/types.hpp"
#include "dynkern/kernels/point_set.hpp"
#include "core/progress.hpp"
#include "tiles/threshold.hpp"

namespace dynkern::engine {


/// With a progress hook, kernel entries computed between two calls of it.
inline constexpr double kStepEntries = 8.0e6;

inline Index blocks(Index n, Index t) { return n <= 0 ? 0 : (n + t - 1) / t; }

inline bool worth_parallel(double entries, Index tasks) {
  return tasks > 1 && entries >= kParallelMinEntries && omp_get_max_threads() > 1;
}

/// task(q) for q ∈ [0, count): on the calling thread, or dynamically
/// scheduled over the OpenMP team (tasks are independent, so the schedule
/// cannot change the result).
template <class Task>
void run_tasks(Index count, bool parallel, const Task& task) {
  if (!parallel) {
    for (Index q = 0; q < count; ++q) task(q);
    return;
  }
#pragma omp parallel for schedule(dynamic, 1)
  for (Index q = 0; q < count; ++q) task(q);
}

/// Scratch memory of one task, 64-byte aligned (Eigen allocation). Up to
/// kKeepDoubles it is a per-thread buffer kept between calls, so that repeated
/// small calls (one-sample prediction) do not allocate; larger requests (huge
/// tile sizes) get their own allocation, freed with the task.
class Scratch {
 public:
  static constexpr Index kKeepDoubles = Index{1} << 18;  // 2 MB
  explicit Scratch(Index size) {
    if (size <= kKeepDoubles) {
      thread_local Vector keep;
      if (keep.size() < size) keep.resize(size);
      data_ = keep.data();
    } else {
      own_.resize(size);
      data_ = own_.data();
    }
  }
  double* data() const { return data_; }

 private:
  Vector own_;
  double* data_ = nullptr;
};

/// Width of the column strips a diagonal tile is computed in.
inline constexpr Index kDiagonalStrip = 64;

/// Lower tile number q (row by row: q = bi(bi+1)/2 + bj, bj ≤ bi) → (bi, bj).
inline void lower_tile(Index q, Index& bi, Index& bj) {
  Index i = static_cast<Index>((std::sqrt(8.0 * static_cast<double>(q) + 1.0) - 1.0) / 2.0);
  while (i > 0 && i * (i + 1) / 2 > q) --i;
  while ((i + 1) * (i + 2) / 2 <= q) ++i;
  bi = i;
  bj = q - i * (i + 1) / 2;
}

/// dst(c, r) = src(r, c) for r < rows, c < cols (both column-major). Rows are
/// taken eight at a time so that each source cache line is read once.
inline void transpose_into(const double* src, Index lds, Index rows, Index cols, double* dst, Index ldd) {
  constexpr Index kStep = 8;
  for (Index r0 = 0; r0 < rows; r0 += kStep) {
    const Index r1 = std::min(rows, r0 + kStep);
    for (Index c = 0; c < cols; ++c) {
      const double* s = src + c * lds;
      for (Index r = r0; r < r1; ++r) dst[c + r * ldd] = s[r];
    }
  }
}

/// K(X, X) into out (n × n, leading dimension ld): lower tiles only, each
/// off-diagonal tile mirrored onto the upper triangle right after it is
/// computed (while in cache). A diagonal tile is computed in column strips of
/// kDiagonalStrip: the part of a strip below its diagonal block straight into
/// `out`, the small diagonal block through scratch memory, so that exactly the
/// lower triangle is written when `fill_upper` is false and no more than
/// about half the tile is computed.
template <class K>
void gram_symmetric(const K& k, const PointSet& x, double* out, Index ld, bool fill_upper, Index t) {
  const Index n = x.size();
  const Index nb = blocks(n, t);
  const Index tiles = nb * (nb + 1) / 2;
  const double entries = 0.5 * static_cast<double>(n) * static_cast<double>(n + 1);
  const auto tile_task = [&](Index q) {
    Index bi = 0;
    Index bj = 0;
    lower_tile(q, bi, bj);
    const Index r0 = bi * t;
    const Index r1 = std::min(n, r0 + t);
    const Index c0 = bj * t;
    const Index c1 = std::min(n, c0 + t);
    if (bi != bj) {
      double* lo = out + r0 + c0 * ld;
      k.tile(x, r0, r1, x, c0, c1, lo, ld);
      if (fill_upper) transpose_into(lo, ld, r1 - r0, c1 - c0, out + c0 + r0 * ld, ld);
      return;
    }
    const Scratch scratch(kDiagonalStrip * kDiagonalStrip);
    double* s = scratch.data();
    for (Index c = r0; c < r1; c += kDiagonalStrip) {
      const Index ce = std::min(r1, c + kDiagonalStrip);
      const Index m = ce - c;
      k.tile(x, c, ce, x, c, ce, s, m);
      double* d = out + c + c * ld;
      for (Index j = 0; j < m; ++j) {
        for (Index i = j; i < m; ++i) d[i + j * ld] = s[i + j * m];
        if (fill_upper) {
          for (Index i = 0; i < j; ++i) d[i + j * ld] = s[j + i * m];  // mirror of the lower entry
        }
      }
      if (ce < r1) {
        double* below = out + ce + c * ld;
        k.tile(x, ce, r1, x, c, ce, below, ld);
        if (fill_upper) transpose_into(below, ld, r1 - ce, m, out + c + ce * ld, ld);
      }
    }
  };
  if (!detail::progress_active()) {
    run_tasks(tiles, worth_parallel(entries, tiles), tile_task);
    return;
  }
  // With a progress hook: panels of whole block rows of about kStepEntries
  // entries, one parallel region each, the hook after each (the tiles are
  // independent: the same bits).
  for (Index b0 = 0; b0 < nb;) {
    Index b1 = b0;
    for (double e = 0.0; b1 < nb && e < kStepEntries; ++b1) {
      e += static_cast<double>(t) * static_cast<double>(std::min(n, (b1 + 1) * t));
    }
    const Index q0 = b0 * (b0 + 1) / 2;
    run_tasks(b1 * (b1 + 1) / 2 - q0, worth_parallel(entries, tiles), [&](Index q) { tile_task(q0 + q); });
    detail::progress_step(b1, nb);
    b0 = b1;
  }
}

/// K(X[xr0, xr1), Y) into out ((xr1 − xr0) × n_y, leading dimension ld).
template <class K>
void gram_cross(const K& k, const PointSet& x, Index xr0, Index xr1, const PointSet& y, double* out, Index ld,
                Index t) {
  const Index nx = xr1 - xr0;
  const Index ny = y.size();
  const Index bx = blocks(nx, t);
  const Index by = blocks(ny, t);
  const double entries = static_cast<double>(nx) * static_cast<double>(ny);
  run_tasks(bx * by, worth_parallel(entries, bx * by), [&](Index q) {
    const Index r0 = (q % bx) * t;
    const Index c0 = (q / bx) * t;
    k.tile(x, xr0 + r0, xr0 + std::min(nx, r0 + t), y, c0, std::min(ny, c0 + t), out + r0 + c0 * ld, ld);
  });
}

/// Width of the column tiles of `gram_times` for a row block of `rows` rows:
/// t, widened to keep the tile area near t² when the block is short (one
/// sample's prediction: one 1 × t² tile instead of many 1 × t ones, whose
/// per-product overhead would dominate).
inline Index times_columns(Index rows, Index t) { return t * std::max<Index>(1, t / std::max<Index>(1, rows)); }

/// out (n_x × c) = K(X, Y)·V without storing K. Definition (which fixes the
/// bits): for each row block bi of t rows, out_bi = Σ_{bj = 0, 1, …} P_{bi,bj}
/// summed in ascending bj from zero, where P_{bi,bj} = K_{bi,bj}·V_bj is one
/// Eigen product of a rows × w kernel tile (w = times_columns(rows, t)).
/// Parallel over row blocks; when there is only one row block (few rows, e.g.
/// prediction of a few samples), the products P_{0,bj} are computed in
/// parallel and then summed in the same order. Both ways give the same bits.
template <class K>
void gram_times(const K& k, const PointSet& x, const PointSet& y, const MatrixCRef& v, MatrixRef out, Index t) {
  using MapM = Eigen::Map<Matrix, Eigen::Aligned64>;
  const Index nx = x.size();
  const Index ny = y.size();
  const Index nc = v.cols();
  const Index bx = blocks(nx, t);
  const double entries = static_cast<double>(nx) * static_cast<double>(ny);
  out.setZero();
  if (nx == 0 || ny == 0 || nc == 0) return;

  // Scratch of one task: a tile (rows × ≤ w, padded to 64 bytes) and its product (rows × nc).
  auto tile_capacity = [&](Index rows) { return (rows * std::min(ny, times_columns(rows, t)) + 7) / 8 * 8; };
  // P_{bi,bj} for the row block starting at r0, into p (rows × nc).
  auto tile_product = [&](Index r0, Index rows, Index bj, double* tile, double* p) {
    const Index w = times_columns(rows, t);
    const Index c0 = bj * w;
    const Index cols = std::min(ny, c0 + w) - c0;
    k.tile(x, r0, r0 + rows, y, c0, c0 + cols, tile, rows);
    MapM(p, rows, nc).noalias() = MapM(tile, rows, cols) * v.middleRows(c0, cols);
  };

  const Index by_single = blocks(ny, times_columns(nx, t));  // column tiles when bx == 1
  if (bx >= 2 || !worth_parallel(entries, by_single)) {
    run_tasks(bx, worth_parallel(entries, bx), [&](Index bi) {
      const Index r0 = bi * t;
      const Index rows = std::min(nx, r0 + t) - r0;
      const Index by = blocks(ny, times_columns(rows, t));
      const Index cap = tile_capacity(rows);
      const Scratch scratch(cap + rows * nc);
      double* tile = scratch.data();
      double* p = tile + cap;
      auto acc = out.middleRows(r0, rows);
      for (Index bj = 0; bj < by; ++bj) {
        tile_product(r0, rows, bj, tile, p);
        acc += MapM(p, rows, nc);
      }
    });
    return;
  }

  // One row block: the products in parallel, then the same ordered sum.
  const Index by = by_single;
  Matrix partial(nx, nc * by);
  run_tasks(by, true, [&](Index bj) {
    const Index cap = tile_capacity(nx);
    const Scratch scratch(cap + nx * nc);
    double* tile = scratch.data();
    double* p = tile + cap;
    tile_product(0, nx, bj, tile, p);
    partial.middleCols(bj * nc, nc) = MapM(p, nx, nc);
  });
  for (Index bj = 0; bj < by; ++bj) out += partial.middleCols(bj * nc, nc);
}

}  // namespace dynkern::engine
