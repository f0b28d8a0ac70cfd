#include "numpy_views.hpp"

#include <string>

#include "dynkern/core/error.hpp"

namespace dynkern::python {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

namespace {

// numpy could not convert `obj` to float64 (pybind11's `ensure` clears the
// error): numpy.asarray raises numpy's own TypeError or ValueError for it
// ("float() argument must be a string or a real number, not 'dict'").
[[noreturn]] void raise_conversion_error(py::handle obj, const char* name) {
  py::module_::import("numpy").attr("asarray")(obj, py::arg("dtype") = "float64");
  throw_invalid(name, "an array of real numbers", "values numpy cannot convert to float64");
}

// The array itself when it is float64/float32 with usable strides, else its float64 conversion.
py::array viewable(py::handle obj, const char* name) {
  if (!py::isinstance<py::array>(obj)) testing::count_conversion();  // a list or other sequence: numpy builds an array
  py::array a = py::array::ensure(obj);
  if (!a) {
    PyErr_Clear();
    a = py::array_t<double, py::array::forcecast>::ensure(obj);
    if (!a) raise_conversion_error(obj, name);
  }
  const char kind = a.dtype().kind();
  if (kind == 'c') throw_invalid(name, "real numbers", "complex values (dtype " + std::string(py::str(a.dtype())) + ")");
  const py::ssize_t item = a.itemsize();
  bool usable = kind == 'f' && (item == 8 || item == 4) && a.dtype().byteorder() != '>';  // native float64/32
  for (py::ssize_t d = 0; usable && d < a.ndim(); ++d) usable = a.strides(d) >= 0 && a.strides(d) % item == 0;
  usable = usable && reinterpret_cast<std::uintptr_t>(a.data()) % static_cast<std::uintptr_t>(item) == 0;
  if (usable) return a;
  testing::count_conversion();
  // numpy converts (ints, bools, objects holding numbers; negative strides): one float64 copy, F order.
  py::array converted = py::array_t<double, py::array::f_style | py::array::forcecast>::ensure(a);
  if (!converted) raise_conversion_error(a, name);
  return converted;
}

}  // namespace

HeldView view_2d(py::handle obj, const char* name) {
  py::array a = viewable(obj, name);
  if (a.ndim() != 2) {
    throw_invalid(name, "a 2-D array (rows = samples)",
                  "a " + std::to_string(a.ndim()) + "-D array of shape " + shape_text(a));
  }
  const py::ssize_t item = a.itemsize();
  StridedView v;
  v.data = a.data();
  v.element = item == 8 ? Element::Float64 : Element::Float32;
  v.rows = a.shape(0);
  v.cols = a.shape(1);
  v.row_stride = a.strides(0) / item;
  v.col_stride = a.strides(1) / item;
  return {v, std::move(a)};
}

HeldView view_1d(py::handle obj, const char* name, Index expected) {
  py::array a = viewable(obj, name);
  if (a.ndim() != 1 || (expected >= 0 && a.shape(0) != expected)) {
    throw_invalid(name, expected >= 0 ? "a 1-D array of " + std::to_string(expected) + " values" : "a 1-D array",
                  "an array of shape " + shape_text(a));
  }
  const py::ssize_t item = a.itemsize();
  StridedView v;
  v.data = a.data();
  v.element = item == 8 ? Element::Float64 : Element::Float32;
  v.rows = a.shape(0);
  v.cols = 1;
  v.row_stride = a.strides(0) / item;
  v.col_stride = v.rows;
  return {v, std::move(a)};
}

py::array to_numpy(Matrix&& m) {
  auto* owned = new Matrix(std::move(m));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<Matrix*>(p); });
  const auto rows = static_cast<py::ssize_t>(owned->rows());
  const auto cols = static_cast<py::ssize_t>(owned->cols());
  const auto item = static_cast<py::ssize_t>(sizeof(double));
  return py::array_t<double>({rows, cols}, {item, item * rows}, owned->data(), free_when_done);
}

py::array to_numpy(Vector&& v) {
  auto* owned = new Vector(std::move(v));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<Vector*>(p); });
  return py::array_t<double>({static_cast<py::ssize_t>(owned->size())}, {static_cast<py::ssize_t>(sizeof(double))},
                             owned->data(), free_when_done);
}

}  // namespace dynkern::python
