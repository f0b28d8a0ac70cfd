// dynkern._dynkern._testing: hooks for the tests (the data pointer the
// library saw, conversion counts, a call that holds the GIL) and C++-side
// timings for the Python-overhead benchmarks (bench/bench_python.py).
#include <chrono>

#include "bindings.hpp"
#include "dynkern/model/predictor.hpp"
#include "numpy_views.hpp"

namespace dynkern::python {

namespace py = pybind11;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// `repeats` passes of Predictor::predict over the rows of X (C++ loop), seconds per call.
double predictor_seconds(Predictor& p, py::handle X, int repeats) {
  const Matrix rows = to_matrix(view_2d(X, "X").view).transpose();  // each sample a contiguous column
  Vector tau(p.dof());
  const auto t0 = Clock::now();
  for (int r = 0; r < repeats; ++r) {
    for (Index s = 0; s < rows.cols(); ++s) (void)p.predict(rows.col(s).data(), tau.data());
  }
  return seconds_since(t0) / (static_cast<double>(repeats) * static_cast<double>(rows.cols()));
}

double batch_predict_seconds(const Model& model, py::handle X) {
  const Matrix x = to_matrix(view_2d(X, "X").view);
  py::gil_scoped_release release;
  const auto t0 = Clock::now();
  const Matrix out = model.predict(x);
  return seconds_since(t0);
}

}  // namespace

void bind_testing(py::module_& m) {
  py::module_ t = m.def_submodule("_testing", "Test and benchmark hooks (not part of the API).");
  t.def("last_core_input", [] { return reinterpret_cast<std::uintptr_t>(testing::last_core_input()); },
        "Address of the data the library was last handed as a matrix (0 after reset).");
  t.def("conversions", &testing::conversions, "Array conversions (copies) made by the module since reset().");
  t.def("reset", &testing::reset);
  t.def("hold_gil", [](double seconds) {
    const auto t0 = Clock::now();
    while (seconds_since(t0) < seconds) {
    }
  }, py::arg("seconds"), "Busy-waits with the GIL held (the negative control of the GIL test).");
  t.def("predictor_seconds", &predictor_seconds, py::arg("predictor"), py::arg("X"), py::arg("repeats"),
        "Seconds per Predictor.predict call in a C++ loop over the rows of X.");
  t.def("batch_predict_seconds", &batch_predict_seconds, py::arg("model"), py::arg("X"),
        "Seconds of one C++ Model::predict on X (already a column-major copy).");
}

}  // namespace dynkern::python
