#include "views.hpp"

#include <algorithm>
#include <atomic>

namespace dynkern::python {

bool StridedView::column_major() const {
  // A single row or column is contiguous whatever its other stride.
  return element == Element::Float64 && rows >= 1 && cols >= 1 && (row_stride == 1 || rows == 1) &&
         (col_stride >= rows || cols == 1) && col_stride >= 1;
}

Index StridedView::outer_stride() const { return cols == 1 ? rows : col_stride; }

bool StridedView::row_major() const {
  return element == Element::Float64 && rows >= 1 && cols >= 1 && (col_stride == 1 || cols == 1) &&
         (row_stride >= cols || rows == 1) && row_stride >= 1;
}

Index StridedView::row_outer_stride() const { return rows == 1 ? cols : row_stride; }

namespace {
template <class T>
Matrix copy_of(const StridedView& v) {
  using Source = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Map<const Source, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>> map(
      static_cast<const T*>(v.data), v.rows, v.cols, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(v.col_stride, v.row_stride));
  return map.template cast<double>();
}

std::atomic<const double*> g_last_input{nullptr};
std::atomic<long> g_conversions{0};
}  // namespace

Matrix to_matrix(const StridedView& view) {
  testing::count_conversion();
  return view.element == Element::Float64 ? copy_of<double>(view) : copy_of<float>(view);
}

namespace testing {
void record_core_input(const double* data) { g_last_input.store(data); }
const double* last_core_input() { return g_last_input.load(); }
void count_conversion() { g_conversions.fetch_add(1); }
long conversions() { return g_conversions.load(); }
void reset() {
  g_last_input.store(nullptr);
  g_conversions.store(0);
}
}  // namespace testing

}  // namespace dynkern::python
