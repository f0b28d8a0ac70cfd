#include "solvers/products.hpp"

#include <Eigen/Core>
#include <algorithm>

namespace dynkern::detail {

namespace {
// Output rows per task of the transposed product AᵀB.
constexpr Index kColChunk = 64;
// Columns of G per task of the symmetric update ZᵀZ: about a quarter of G
// (at least 4 tasks, so that two threads share the triangle's uneven panels
// evenly), rounded up to 32 columns, at most 256 (the fastest of 64…512 in a
// scratch sweep at p = 1000 on the 2-core EPYC: 117 GFLOP/s, 128 → 112,
// 512 → 82). Depends on p only.
Index gram_panel_width(Index p) {
  const Index quarter = (p + 3) / 4;
  return std::clamp<Index>((quarter + 31) / 32 * 32, 32, 256);
}
}  // namespace

void add_product_nn(MatrixRef c, const MatrixCRef& a, const MatrixCRef& b, double alpha) {
  const Index r = c.rows();
  const Index tasks = (r + kRowChunk - 1) / kRowChunk;
#pragma omp parallel for schedule(dynamic, 1) if (tasks > 1)
  for (Index t = 0; t < tasks; ++t) {
    const Index r0 = t * kRowChunk;
    const Index rr = std::min(kRowChunk, r - r0);
    c.middleRows(r0, rr).noalias() += alpha * (a.middleRows(r0, rr) * b);
  }
}

void add_product_nt(MatrixRef c, const MatrixCRef& a, const MatrixCRef& b, double alpha) {
  const Index r = c.rows();
  const Index tasks = (r + kRowChunk - 1) / kRowChunk;
#pragma omp parallel for schedule(dynamic, 1) if (tasks > 1)
  for (Index t = 0; t < tasks; ++t) {
    const Index r0 = t * kRowChunk;
    const Index rr = std::min(kRowChunk, r - r0);
    c.middleRows(r0, rr).noalias() += alpha * (a.middleRows(r0, rr) * b.transpose());
  }
}

void add_product_tn(MatrixRef c, const MatrixCRef& a, const MatrixCRef& b) {
  const Index d = c.rows();
  const Index tasks = (d + kColChunk - 1) / kColChunk;
#pragma omp parallel for schedule(dynamic, 1) if (tasks > 1)
  for (Index t = 0; t < tasks; ++t) {
    const Index c0 = t * kColChunk;
    const Index w = std::min(kColChunk, d - c0);
    c.middleRows(c0, w).noalias() += a.middleCols(c0, w).transpose() * b;
  }
}

void add_gram_tn(MatrixRef g, const MatrixCRef& z) {
  const Index p = g.rows();
  const Index width = gram_panel_width(p);
  const Index tasks = (p + width - 1) / width;
  // Panels in order of decreasing work (the first has the most rows below it).
#pragma omp parallel for schedule(dynamic, 1) if (tasks > 1)
  for (Index t = 0; t < tasks; ++t) {
    const Index c0 = t * width;
    const Index w = std::min(width, p - c0);
    const auto panel = z.middleCols(c0, w);
    g.block(c0, c0, w, w).selfadjointView<Eigen::Lower>().rankUpdate(panel.transpose());
    const Index below = p - c0 - w;
    if (below > 0) g.block(c0 + w, c0, below, w).noalias() += z.middleCols(c0 + w, below).transpose() * panel;
  }
}

}  // namespace dynkern::detail
