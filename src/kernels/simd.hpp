#pragma once
// The vectorised tile driver shared by all kernels (private).
//
// A kernel supplies a *body*: given one panel of kLanes rows of A (one SIMD
// vector per feature) and C columns of B, it returns the C vectors of kernel
// values. The driver walks a tile panel by panel and column group by column
// group and stores the results. Every entry is computed by the same sequence
// of IEEE operations whatever its position in the tile, the tile's position
// in the matrix, the tile size or the thread that runs it: partial panels are
// padded and computed in full vectors (never by a scalar remainder loop), and
// a column's accumulators never mix with another column's. Hence kernel
// matrices are bitwise independent of the tiling and of the thread count.

#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <vector>

#include "dynkern/kernels/point_set.hpp"

namespace dynkern::detail {

/// One SIMD vector of doubles of the widest ISA enabled at compile time
/// (8 lanes with AVX-512, 4 with AVX2, 2 with SSE2).
using Vec = xsimd::batch<double>;
inline constexpr Index kLanes = static_cast<Index>(Vec::size);
/// Columns of B handled together (register blocking: each A load is reused C times).
inline constexpr int kColumnBlock = 4;
/// Features packed on the stack for a partial panel; wider point sets use the heap.
inline constexpr Index kMaxStackFeatures = 64;
/// Columns per transposed chunk (see `run_tile`).
inline constexpr Index kTransposeChunk = 256;

inline Vec load(const double* p) { return Vec::load_unaligned(p); }

/// Fills out[i − i0 + (j − j0)·ld] = body(a_i, b_j) for i ∈ [i0, i1), j ∈ [j0, j1).
///
/// `Body` provides `template <int C> void eval(const double* panel, Index ps,
/// const double* bcols, Index ldb, Vec* result) const`, where feature f of the
/// panel's rows is the vector at panel + f·ps and feature f of column c is
/// bcols[f·ldb + c]. The body must be symmetric in its two arguments entry by
/// entry (the same bits for k(a, b) and k(b, a)): a tile with fewer rows than
/// lanes is computed transposed, vectorised over its columns.
template <class Body>
void run_tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out, Index ld,
              const Body& body) {
  const Index rows = i1 - i0;
  const Index cols = j1 - j0;
  if (rows <= 0 || cols <= 0) return;

  if (rows < kLanes && cols > rows) {
    // Few rows (one test sample against many training samples): vectorise
    // over the columns instead, through a transposed chunk on the stack.
    alignas(64) double t[kTransposeChunk * kLanes];
    for (Index c0 = j0; c0 < j1; c0 += kTransposeChunk) {
      const Index len = std::min(kTransposeChunk, j1 - c0);
      run_tile(b, c0, c0 + len, a, i0, i1, t, len, body);
      for (Index i = 0; i < rows; ++i) {
        for (Index c = 0; c < len; ++c) out[i + (c0 - j0 + c) * ld] = t[c + i * len];
      }
    }
    return;
  }

  const Matrix& A = a.features;
  const Matrix& B = b.features;
  const Index d = A.cols();
  const Index lda = A.outerStride();
  const Index ldb = B.outerStride();

  alignas(64) double stack_pack[kMaxStackFeatures * kLanes];
  std::vector<double> heap_pack;
  double* pack = stack_pack;
  alignas(64) double lane_buf[kLanes];

  for (Index p0 = i0; p0 < i1; p0 += kLanes) {
    const Index pr = std::min(kLanes, i1 - p0);
    const double* panel = A.data() + p0;
    Index ps = lda;
    if (pr < kLanes) {
      // Partial panel: copy its rows, padding with copies of its first row so
      // that the unused lanes hold ordinary values.
      if (d > kMaxStackFeatures && heap_pack.empty()) {
        heap_pack.resize(static_cast<std::size_t>(d * kLanes));
        pack = heap_pack.data();
      }
      for (Index f = 0; f < d; ++f) {
        for (Index l = 0; l < kLanes; ++l) pack[f * kLanes + l] = A(p0 + (l < pr ? l : 0), f);
      }
      panel = pack;
      ps = kLanes;
    }
    double* o = out + (p0 - i0);
    Vec r[kColumnBlock];
    Index j = j0;
    for (; j + kColumnBlock <= j1; j += kColumnBlock) {
      body.template eval<kColumnBlock>(panel, ps, B.data() + j, ldb, r);
      for (int c = 0; c < kColumnBlock; ++c) {
        double* oc = o + (j - j0 + c) * ld;
        if (pr == kLanes) {
          r[c].store_unaligned(oc);
        } else {
          r[c].store_aligned(lane_buf);
          std::copy(lane_buf, lane_buf + pr, oc);
        }
      }
    }
    for (; j < j1; ++j) {
      body.template eval<1>(panel, ps, B.data() + j, ldb, r);
      double* oc = o + (j - j0) * ld;
      if (pr == kLanes) {
        r[0].store_unaligned(oc);
      } else {
        r[0].store_aligned(lane_buf);
        std::copy(lane_buf, lane_buf + pr, oc);
      }
    }
  }
}

/// Σ over features f ∈ [f0, f1) of (a_f − b_f)², added to `acc` (differences
/// form: exact for coincident points, no cancellation).
template <int C>
inline void add_squared_differences(const double* panel, Index ps, const double* bcols, Index ldb, Index f0,
                                    Index f1, Vec* acc) {
  for (Index f = f0; f < f1; ++f) {
    const Vec av = load(panel + f * ps);
    const double* bf = bcols + f * ldb;
    for (int c = 0; c < C; ++c) {
      const Vec t = av - Vec(bf[c]);
      acc[c] = xsimd::fma(t, t, acc[c]);
    }
  }
}

/// Σ over features f ∈ [f0, f1) of a_f·b_f, added to `acc`.
template <int C>
inline void add_products(const double* panel, Index ps, const double* bcols, Index ldb, Index f0, Index f1,
                         Vec* acc) {
  for (Index f = f0; f < f1; ++f) {
    const Vec av = load(panel + f * ps);
    const double* bf = bcols + f * ldb;
    for (int c = 0; c < C; ++c) acc[c] = xsimd::fma(av, Vec(bf[c]), acc[c]);
  }
}

}  // namespace dynkern::detail
