#pragma once
// The parts of the compiled module `dynkern._dynkern`, one function per area.

#include <pybind11/pybind11.h>

#include "fit_adapter.hpp"

namespace dynkern::python {

void bind_model(pybind11::module_& m);    // Model, load_model, Predictor
void bind_fit(pybind11::module_& m);      // FitSettings, _fit
void bind_robot(pybind11::module_& m);    // Robot, _simulate
void bind_kernels(pybind11::module_& m);  // gram, set_num_threads, num_threads
void bind_testing(pybind11::module_& m);  // _testing: zero-copy and GIL hooks, C++-side timings

/// One joint's hyper-parameters as a dict: kernel, sigma, sigma_rbfs, delta,
/// trace_scale, ignore_q, lambda, taper_radius.
pybind11::dict to_dict(const JointChoice& choice);

}  // namespace dynkern::python
