// dynkern._dynkern: the compiled core of the Python package `dynkern`
// (python/dynkern/ holds the pure-Python layer; docs/python.md).
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "dynkern/version.hpp"
#include "errors.hpp"

PYBIND11_MODULE(_dynkern, m) {
  namespace dp = dynkern::python;
  m.doc() = "The compiled core of dynkern (C++), used through the package `dynkern`.";
  m.attr("__version__") = dynkern::kVersionString;
  dp::register_errors(m);
  dp::bind_kernels(m);
  dp::bind_model(m);
  dp::bind_fit(m);
  dp::bind_robot(m);
  dp::bind_testing(m);
}
