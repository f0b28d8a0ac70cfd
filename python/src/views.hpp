#pragma once
// Read-only views of the caller's 2-D arrays (numpy memory, any strides) and
// the two ways the library can take them: as a `MatrixCRef` without a copy
// when the layout is column-major float64, or as one owned copy. No pybind11
// here: the fit adapter and the bindings share these.

#include <cstdint>
#include <utility>

#include "dynkern/core/types.hpp"

namespace dynkern::python {

/// The element type of a viewed array.
enum class Element { Float64, Float32 };

/// A 2-D array of the caller: `rows` × `cols` values of `element` at
/// `data + i·row_stride + j·col_stride` (strides in elements, ≥ 0). Not owned:
/// whoever made the view keeps the memory alive while it is used.
struct StridedView {
  const void* data = nullptr;
  Element element = Element::Float64;
  Index rows = 0;
  Index cols = 0;
  Index row_stride = 0;
  Index col_stride = 0;

  /// Float64 with unit row stride: a column-major matrix the library's
  /// `MatrixCRef` can view as it is.
  bool column_major() const;
  /// The column stride of the column-major view (any value ≥ rows for one column).
  Index outer_stride() const;
};

/// One owned column-major float64 copy of `view` (any layout, float32
/// widened). Counts one conversion (`testing::conversions`). O(rows·cols).
Matrix to_matrix(const StridedView& view);

namespace testing {
/// Test hooks: the data pointer of the last matrix handed to the library by
/// `with_column_major`, and the number of array conversions (copies) made by
/// this module since the last `reset`. Thread-safe (atomics).
void record_core_input(const double* data);
const double* last_core_input();
void count_conversion();
long conversions();
void reset();
}  // namespace testing

/// Calls `f(const MatrixCRef&)` on `view`: without a copy when the view is
/// column-major float64 (the library then reads the caller's memory), else
/// on one converted copy. The pointer the library sees is recorded for the
/// zero-copy tests.
template <class F>
decltype(auto) with_column_major(const StridedView& view, F&& f) {
  if (view.column_major()) {
    const Eigen::Map<const Matrix, 0, Eigen::OuterStride<>> map(static_cast<const double*>(view.data), view.rows,
                                                                  view.cols,
                                                                  Eigen::OuterStride<>(view.outer_stride()));
    const MatrixCRef ref(map);
    testing::record_core_input(ref.data());
    return std::forward<F>(f)(ref);
  }
  const Matrix copy = to_matrix(view);
  const MatrixCRef ref(copy);
  testing::record_core_input(ref.data());
  return std::forward<F>(f)(ref);
}

}  // namespace dynkern::python
