#include "errors.hpp"

#include <string>

#include "fit_adapter.hpp"

namespace dynkern::python {

namespace {
PyObject* numerical_error = nullptr;
}  // namespace

void register_errors(pybind11::module_& m) {
  namespace py = pybind11;
  // A module attribute for the lifetime of the interpreter: deliberately never
  // released (a static would decrement it after the interpreter is gone).
  auto& type = *new py::exception<NumericalFailure>(m, "NumericalError", PyExc_RuntimeError);
  type.doc() =
      "A numerical failure: a matrix not numerically positive definite, an iteration that did not converge, "
      "non-finite values produced by the computation. The message says what happened and what to try "
      "(e.g. 'increase lambda').";
  numerical_error = type.ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const NumericalFailure& e) {
      PyErr_SetString(numerical_error, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const InvalidArgument& e) {  // DataError too: malformed file content is invalid data
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

void throw_numerical(Status status, const std::string& message) {
  throw NumericalFailure(message.empty() ? std::string(to_string(status)) : message);
}

}  // namespace dynkern::python
