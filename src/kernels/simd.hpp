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

/// exp(x) for x ≤ 0 (Gaussian kernels). x is first raised to −750, where exp
/// is already 0 (the smallest subnormal is exp(−745.1)), so the result is
/// bitwise xsimd::exp(x) for every x ≥ −750 — and −∞ or NaN arguments (from
/// distances overflowing on huge inputs) never reach xsimd's double → int64
/// conversion, which is undefined behaviour for them (found by UBSan under
/// tests/fuzz/fuzz_model).
inline Vec exp_nonpositive(Vec x) { return xsimd::exp(xsimd::max(x, Vec(-750.0))); }

/// Full panels handled together when a column is computed alone (the single
/// column of a one-sample evaluation): P independent accumulator chains hide
/// the FMA latency.
inline constexpr int kRowBlock = 4;

/// Stores a result vector into the `pr` rows of column `oc`.
inline void store_rows(const Vec& v, Index pr, double* oc) {
  if (pr == kLanes) {
    v.store_unaligned(oc);
  } else {
    alignas(64) double lane_buf[kLanes];
    v.store_aligned(lane_buf);
    std::copy(lane_buf, lane_buf + pr, oc);
  }
}

/// Fills out[i − i0 + (j − j0)·ld] = body(a_i, b_j) for i ∈ [i0, i1), j ∈ [j0, j1).
///
/// `Body` provides `template <int P, int C> void eval(const double* panel,
/// Index ps, const double* bcols, Index ldb, Vec* result) const`: P panels of
/// kLanes rows, feature f of panel p at panel + f·ps + p·kLanes, against C
/// columns, feature f of column c at bcols[f·ldb + c]; result[p·C + c]. Each
/// entry must be computed by the same operations whatever P and C, and the
/// body must be symmetric in its two arguments entry by entry (the same bits
/// for k(a, b) and k(b, a)): a tile with fewer rows than lanes is computed
/// transposed, vectorised over its columns.
template <class Body>
void run_tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out, Index ld,
              const Body& body);

/// `run_tile` of a tile with fewer rows than lanes (one test sample against
/// many training samples): vectorised over the columns instead, through a
/// transposed chunk on the stack (the body is symmetric entry by entry).
template <class Body>
void run_tile_transposed(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
                         Index ld, const Body& body) {
  const Index rows = i1 - i0;
  alignas(64) double t[kTransposeChunk * kLanes];
  for (Index c0 = j0; c0 < j1; c0 += kTransposeChunk) {
    const Index len = std::min(kTransposeChunk, j1 - c0);
    run_tile(b, c0, c0 + len, a, i0, i1, t, len, body);
    for (Index i = 0; i < rows; ++i) {
      for (Index c = 0; c < len; ++c) out[i + (c0 - j0 + c) * ld] = t[c + i * len];
    }
  }
}

template <class Body>
void run_tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out, Index ld,
              const Body& body) {
  const Index rows = i1 - i0;
  const Index cols = j1 - j0;
  if (rows <= 0 || cols <= 0) return;
  if (rows < kLanes && cols > rows) {
    run_tile_transposed(a, i0, i1, b, j0, j1, out, ld, body);
    return;
  }

  const Matrix& A = a.features;
  const Matrix& B = b.features;
  const Index d = A.cols();
  const Index lda = A.outerStride();
  const Index ldb = B.outerStride();
  const Index jb_end = j0 + (cols / kColumnBlock) * kColumnBlock;  // end of the full column blocks

  alignas(64) double stack_pack[kMaxStackFeatures * kLanes];
  std::vector<double> heap_pack;
  Vec r[kRowBlock * kColumnBlock];

  // One panel (full, straight from A, or partial, packed) against all columns.
  auto one_panel = [&](Index p0, const double* panel, Index ps, Index pr) {
    double* o = out + (p0 - i0);
    for (Index j = j0; j < jb_end; j += kColumnBlock) {
      body.template eval<1, kColumnBlock>(panel, ps, B.data() + j, ldb, r);
      for (int c = 0; c < kColumnBlock; ++c) store_rows(r[c], pr, o + (j - j0 + c) * ld);
    }
    for (Index j = jb_end; j < j1; ++j) {
      body.template eval<1, 1>(panel, ps, B.data() + j, ldb, r);
      store_rows(r[0], pr, o + (j - j0) * ld);
    }
  };

  Index p0 = i0;
  // Groups of kRowBlock full panels: column blocks panel by panel, the
  // remaining single columns for all panels of the group at once.
  for (; p0 + kRowBlock * kLanes <= i1; p0 += kRowBlock * kLanes) {
    double* o = out + (p0 - i0);
    for (Index j = j0; j < jb_end; j += kColumnBlock) {
      for (int p = 0; p < kRowBlock; ++p) {
        body.template eval<1, kColumnBlock>(A.data() + p0 + p * kLanes, lda, B.data() + j, ldb, r);
        for (int c = 0; c < kColumnBlock; ++c) r[c].store_unaligned(o + p * kLanes + (j - j0 + c) * ld);
      }
    }
    for (Index j = jb_end; j < j1; ++j) {
      body.template eval<kRowBlock, 1>(A.data() + p0, lda, B.data() + j, ldb, r);
      for (int p = 0; p < kRowBlock; ++p) r[p].store_unaligned(o + p * kLanes + (j - j0) * ld);
    }
  }
  for (; p0 + kLanes <= i1; p0 += kLanes) one_panel(p0, A.data() + p0, lda, kLanes);
  if (p0 < i1) {
    // Partial panel: copy its rows, padding with copies of its first row so
    // that the unused lanes hold ordinary values.
    const Index pr = i1 - p0;
    double* pack = stack_pack;
    if (d > kMaxStackFeatures) {
      heap_pack.resize(static_cast<std::size_t>(d * kLanes));
      pack = heap_pack.data();
    }
    for (Index f = 0; f < d; ++f) {
      for (Index l = 0; l < kLanes; ++l) pack[f * kLanes + l] = A(p0 + (l < pr ? l : 0), f);
    }
    one_panel(p0, pack, kLanes, pr);
  }
}

/// Σ over features f ∈ [f0, f1) of (a_f − b_f)², added to acc[p·C + c]
/// (differences form: exact for coincident points, no cancellation).
template <int P, int C>
inline void add_squared_differences(const double* panel, Index ps, const double* bcols, Index ldb, Index f0,
                                    Index f1, Vec* acc) {
  for (Index f = f0; f < f1; ++f) {
    const double* bf = bcols + f * ldb;
    for (int p = 0; p < P; ++p) {
      const Vec av = load(panel + f * ps + p * kLanes);
      for (int c = 0; c < C; ++c) {
        const Vec t = av - Vec(bf[c]);
        acc[p * C + c] = xsimd::fma(t, t, acc[p * C + c]);
      }
    }
  }
}

/// Two sums of products at once, u over features [f0, f0 + n) into u_acc and
/// w over [g0, g0 + n) into w_acc: two independent FMA chains per entry.
template <int P, int C>
inline void add_product_pairs(const double* panel, Index ps, const double* bcols, Index ldb, Index f0, Index g0,
                              Index n, Vec* u_acc, Vec* w_acc) {
  for (Index k = 0; k < n; ++k) {
    const double* bu = bcols + (f0 + k) * ldb;
    const double* bw = bcols + (g0 + k) * ldb;
    for (int p = 0; p < P; ++p) {
      const Vec au = load(panel + (f0 + k) * ps + p * kLanes);
      const Vec aw = load(panel + (g0 + k) * ps + p * kLanes);
      for (int c = 0; c < C; ++c) {
        u_acc[p * C + c] = xsimd::fma(au, Vec(bu[c]), u_acc[p * C + c]);
        w_acc[p * C + c] = xsimd::fma(aw, Vec(bw[c]), w_acc[p * C + c]);
      }
    }
  }
}

/// Σ over features f ∈ [f0, f1) of a_f·b_f, added to acc[p·C + c].
template <int P, int C>
inline void add_products(const double* panel, Index ps, const double* bcols, Index ldb, Index f0, Index f1,
                         Vec* acc) {
  for (Index f = f0; f < f1; ++f) {
    const double* bf = bcols + f * ldb;
    for (int p = 0; p < P; ++p) {
      const Vec av = load(panel + f * ps + p * kLanes);
      for (int c = 0; c < C; ++c) acc[p * C + c] = xsimd::fma(av, Vec(bf[c]), acc[p * C + c]);
    }
  }
}

}  // namespace dynkern::detail
