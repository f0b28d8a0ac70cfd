#pragma once
// Library exceptions as Python exceptions, with the library's one-line
// messages: invalid arguments and data → ValueError, files → OSError,
// numerical failure → dynkern.NumericalError (a RuntimeError).

#include <pybind11/pybind11.h>

#include "dynkern/core/error.hpp"

namespace dynkern::python {

/// Thrown by callbacks into Python (progress, signals) when Python has an
/// exception pending: it unwinds the library, and the binding that released
/// the GIL re-raises the pending Python exception (`reraise_pending`).
struct PythonErrorPending {};

/// Creates `dynkern.NumericalError` in `m` and registers the translation of
/// the library's exceptions.
void register_errors(pybind11::module_& m);

/// Raises `dynkern.NumericalError` with `message` for a `Status` other than
/// Successful from a call that reports one.
[[noreturn]] void throw_numerical(Status status, const std::string& message);

/// Runs `f()` with the GIL released; a `PythonErrorPending` thrown inside is
/// turned back into the pending Python exception once the GIL is held again.
template <class F>
decltype(auto) without_gil(F&& f) {
  try {
    pybind11::gil_scoped_release release;
    return f();
  } catch (const PythonErrorPending&) {
    throw pybind11::error_already_set();
  }
}

}  // namespace dynkern::python
