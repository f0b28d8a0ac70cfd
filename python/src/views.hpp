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
  /// Float64 with unit column stride: a row-major matrix (C order) the
  /// library's `RowMatrixCRef` can view as it is.
  bool row_major() const;
  /// The row stride of the row-major view (any value ≥ cols for one row).
  Index row_outer_stride() const;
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
namespace detail {
// `f` on a `Ref` (MatrixCRef or RowMatrixCRef) of `m`, recording the pointer the library sees.
template <class Ref, class M, class F>
decltype(auto) call_on(const M& m, F&& f) {
  const Ref ref(m);
  testing::record_core_input(ref.data());
  return std::forward<F>(f)(ref);
}

// The view's float64 memory as an Eigen map of `Stored` (column- or row-major) with outer stride `outer`.
template <class Stored>
Eigen::Map<const Stored, 0, Eigen::OuterStride<>> map_of(const StridedView& view, Index outer) {
  return {static_cast<const double*>(view.data), view.rows, view.cols, Eigen::OuterStride<>(outer)};
}
}  // namespace detail

template <class F>
decltype(auto) with_column_major(const StridedView& view, F&& f) {
  if (view.column_major()) {
    return detail::call_on<MatrixCRef>(detail::map_of<Matrix>(view, view.outer_stride()), std::forward<F>(f));
  }
  return detail::call_on<MatrixCRef>(to_matrix(view), std::forward<F>(f));
}

/// Calls `by_columns(const MatrixCRef&)` when `view` is column-major float64,
/// `by_rows(const RowMatrixCRef&)` when it is row-major float64 (both on the
/// caller's memory), else `by_columns` on one converted copy. The pointer the
/// library sees is recorded for the zero-copy tests.
template <class ByColumns, class ByRows>
decltype(auto) with_either_order(const StridedView& view, ByColumns&& by_columns, ByRows&& by_rows) {
  if (!view.column_major() && view.row_major()) {
    return detail::call_on<RowMatrixCRef>(detail::map_of<RowMatrix>(view, view.row_outer_stride()),
                                          std::forward<ByRows>(by_rows));
  }
  return with_column_major(view, std::forward<ByColumns>(by_columns));
}

}  // namespace dynkern::python
