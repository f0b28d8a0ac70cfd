#include "dynkern/tiles/gram.hpp"

#include <string>

#include "dynkern/core/error.hpp"
#include "tiles/engine.hpp"

namespace dynkern {

namespace {
void check_shape(const char* what, Index rows, Index cols, Index want_rows, Index want_cols) {
  if (rows != want_rows || cols != want_cols) {
    throw_invalid(what, std::to_string(want_rows) + " x " + std::to_string(want_cols),
                  std::to_string(rows) + " x " + std::to_string(cols));
  }
}
void check_compatible(const PointSet& x, const PointSet& y) {
  if (x.features.cols() != y.features.cols()) {
    throw_invalid("point sets", "features of one kernel (equal widths)",
                  std::to_string(x.features.cols()) + " vs " + std::to_string(y.features.cols()));
  }
}
}  // namespace

void TileOptions::validate() const {
  if (tile_size < 1) throw_invalid("tile_size", ">= 1", std::to_string(tile_size));
}

void gram_symmetric_into(const Kernel& kernel, const PointSet& x, MatrixRef out, bool fill_upper,
                         const TileOptions& options) {
  options.validate();
  check_shape("gram_symmetric output", out.rows(), out.cols(), x.size(), x.size());
  kernel.visit([&](const auto& k) { engine::gram_symmetric(k, x, out, fill_upper, options.tile_size); });
}

Matrix gram_symmetric(const Kernel& kernel, const PointSet& x, const TileOptions& options) {
  Matrix out(x.size(), x.size());
  gram_symmetric_into(kernel, x, out, true, options);
  return out;
}

void gram_cross_into(const Kernel& kernel, const PointSet& x, const PointSet& y, MatrixRef out,
                     const TileOptions& options) {
  options.validate();
  check_compatible(x, y);
  check_shape("gram_cross output", out.rows(), out.cols(), x.size(), y.size());
  kernel.visit([&](const auto& k) { engine::gram_cross(k, x, y, out, options.tile_size); });
}

Matrix gram_cross(const Kernel& kernel, const PointSet& x, const PointSet& y, const TileOptions& options) {
  Matrix out(x.size(), y.size());
  gram_cross_into(kernel, x, y, out, options);
  return out;
}

Matrix gram_times(const Kernel& kernel, const PointSet& x, const PointSet& y, const MatrixCRef& v,
                  const TileOptions& options) {
  options.validate();
  check_compatible(x, y);
  if (v.rows() != y.size()) throw_invalid("gram_times V rows", std::to_string(y.size()), std::to_string(v.rows()));
  Matrix out(x.size(), v.cols());
  kernel.visit([&](const auto& k) { engine::gram_times(k, x, y, v, out, options.tile_size); });
  return out;
}

void for_each_row_block(const Kernel& kernel, const PointSet& x, const PointSet& y, Index block_rows,
                        const std::function<void(Index, const MatrixCRef&)>& consume, const TileOptions& options) {
  options.validate();
  check_compatible(x, y);
  if (block_rows < 1) throw_invalid("block_rows", ">= 1", std::to_string(block_rows));
  const Index nx = x.size();
  Matrix block(std::min(block_rows, nx), y.size());
  PointSet rows;
  for (Index r0 = 0; r0 < nx; r0 += block_rows) {
    const Index r = std::min(block_rows, nx - r0);
    rows.features = x.features.middleRows(r0, r);
    auto view = block.topRows(r);
    kernel.visit([&](const auto& k) { engine::gram_cross(k, rows, y, view, options.tile_size); });
    consume(r0, view);
  }
}

}  // namespace dynkern
