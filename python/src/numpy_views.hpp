#pragma once
// numpy arrays in and out: views of the caller's arrays without copies where
// the layout allows (float64 and float32 at any non-negative, element-aligned
// strides), one conversion otherwise; results handed to numpy without a copy.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "dynkern/core/types.hpp"
#include "views.hpp"

namespace dynkern::python {

namespace py = pybind11;

/// A `StridedView` together with the Python object whose memory it views
/// (the caller's array, or its one float64 conversion), kept alive with it.
struct HeldView {
  StridedView view;
  py::object owner;
};

/// A 2-D view of `obj` (a numpy array or anything numpy converts) for the
/// parameter `name`. float64 and float32 arrays are viewed in place; other
/// numeric types (ints, bools, object arrays of numbers) are converted once
/// to float64. Throws `InvalidArgument` ("X: expected a 2-D array …") for
/// another number of dimensions or complex values; numpy's TypeError/ValueError
/// propagate for values that are not numbers. Needs the GIL.
HeldView view_2d(py::handle obj, const char* name);

/// As `view_2d` for a 1-D array of `expected` values (`expected` < 0: any).
HeldView view_1d(py::handle obj, const char* name, Index expected);

/// numpy's spelling of the array's shape: "(3, 4)", "(5,)".
std::string shape_text(const py::array& a);

/// A numpy array (F order) that takes over the matrix's buffer: no copy; the
/// buffer is freed with the array.
py::array to_numpy(Matrix&& m);
/// A 1-D numpy array taking over the vector's buffer.
py::array to_numpy(Vector&& v);

}  // namespace dynkern::python
