#include "dynkern/tiles/gram.hpp"

#include <cstdint>
#include <string>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "dynkern/core/error.hpp"
#include "dynkern/core/resources.hpp"
#include "tiles/engine.hpp"

namespace dynkern {

namespace {
std::string shape(Index rows, Index cols) { return std::to_string(rows) + " x " + std::to_string(cols); }

void check_shape(const char* what, Index rows, Index cols, Index want_rows, Index want_cols) {
  if (rows != want_rows || cols != want_cols) throw_invalid(what, shape(want_rows, want_cols), shape(rows, cols));
}

// A fresh n × n matrix for a kernel matrix. Its pages are not touched yet:
// on Linux, ask for transparent huge pages first (THP "madvise" mode, the
// Debian default), which turns the first-touch cost of a 200 MB Gram matrix
// from ~50 000 page faults into ~100. A hint only: ignored where unsupported.
Matrix untouched_matrix(Index rows, Index cols) {
  require_memory("a " + shape(rows, cols) + " kernel matrix",
                 8.0 * static_cast<double>(rows) * static_cast<double>(cols));
  Matrix m(rows, cols);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const std::uintptr_t begin = reinterpret_cast<std::uintptr_t>(m.data());
  const std::uintptr_t end = begin + static_cast<std::uintptr_t>(m.size()) * sizeof(double);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  if (end > first + kHuge) {
    madvise(reinterpret_cast<void*>(first), (end - first) & ~(kHuge - 1), MADV_HUGEPAGE);
  }
#endif
  return m;
}

void check_points(const Kernel& kernel, const PointSet& p, const char* what) {
  if (p.features.cols() != kernel.feature_count()) {
    throw_invalid(what, std::to_string(kernel.feature_count()) + " feature columns (prepared by " +
                            kernel.describe() + ")",
                  std::to_string(p.features.cols()));
  }
}
}  // namespace

void TileOptions::validate() const {
  if (tile_size < 1) throw_invalid("tile_size", ">= 1", std::to_string(tile_size));
}

void gram_symmetric_into(const Kernel& kernel, const PointSet& x, MatrixRef out, bool fill_upper,
                         const TileOptions& options) {
  options.validate();
  check_points(kernel, x, "gram_symmetric points");
  check_shape("gram_symmetric output", out.rows(), out.cols(), x.size(), x.size());
  kernel.visit([&](const auto& k) {
    engine::gram_symmetric(k, x, out.data(), out.outerStride(), fill_upper, options.tile_size);
  });
}

Matrix gram_symmetric(const Kernel& kernel, const PointSet& x, const TileOptions& options) {
  Matrix out = untouched_matrix(x.size(), x.size());
  gram_symmetric_into(kernel, x, out, true, options);
  return out;
}

void gram_cross_into(const Kernel& kernel, const PointSet& x, const PointSet& y, MatrixRef out,
                     const TileOptions& options) {
  options.validate();
  check_points(kernel, x, "gram_cross points x");
  check_points(kernel, y, "gram_cross points y");
  check_shape("gram_cross output", out.rows(), out.cols(), x.size(), y.size());
  kernel.visit([&](const auto& k) {
    engine::gram_cross(k, x, 0, x.size(), y, out.data(), out.outerStride(), options.tile_size);
  });
}

Matrix gram_cross(const Kernel& kernel, const PointSet& x, const PointSet& y, const TileOptions& options) {
  Matrix out = untouched_matrix(x.size(), y.size());
  gram_cross_into(kernel, x, y, out, options);
  return out;
}

void gram_times_into(const Kernel& kernel, const PointSet& x, const PointSet& y, const MatrixCRef& v,
                     MatrixRef out, const TileOptions& options) {
  options.validate();
  check_points(kernel, x, "gram_times points x");
  check_points(kernel, y, "gram_times points y");
  check_shape("gram_times V", v.rows(), v.cols(), y.size(), v.cols());
  check_shape("gram_times output", out.rows(), out.cols(), x.size(), v.cols());
  kernel.visit([&](const auto& k) { engine::gram_times(k, x, y, v, out, options.tile_size); });
}

Matrix gram_times(const Kernel& kernel, const PointSet& x, const PointSet& y, const MatrixCRef& v,
                  const TileOptions& options) {
  Matrix out(x.size(), v.cols());
  gram_times_into(kernel, x, y, v, out, options);
  return out;
}

void for_each_row_block(const Kernel& kernel, const PointSet& x, const PointSet& y, Index block_rows,
                        const std::function<void(Index, const MatrixCRef&)>& consume, const TileOptions& options) {
  options.validate();
  check_points(kernel, x, "for_each_row_block points x");
  check_points(kernel, y, "for_each_row_block points y");
  if (block_rows < 1) throw_invalid("block_rows", ">= 1", std::to_string(block_rows));
  const Index nx = x.size();
  if (nx == 0) return;
  Matrix block(std::min(block_rows, nx), y.size());
  for (Index r0 = 0; r0 < nx; r0 += block_rows) {
    const Index r = std::min(block_rows, nx - r0);
    kernel.visit([&](const auto& k) {
      engine::gram_cross(k, x, r0, r0 + r, y, block.data(), block.rows(), options.tile_size);
    });
    consume(r0, block.topRows(r));
    detail::progress_step(r0 + r, nx);
  }
}

}  // namespace dynkern
