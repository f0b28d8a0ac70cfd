// FitSettings and _fit: the entry of dynkern.KernelRidge.fit into the fit adapter.
#include <limits>
#include <memory>
#include <string>

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "errors.hpp"
#include "numpy_views.hpp"

namespace dynkern::python {

namespace py = pybind11;

py::dict to_dict(const JointChoice& c) {
  py::dict d;
  if (!c.has_kernel) {  // the physics mean alone (kernel='none')
    const double nan = std::numeric_limits<double>::quiet_NaN();
    d["kernel"] = "none";
    for (const char* key : {"sigma", "sigma_rbfs", "delta", "trace_scale", "lambda", "taper_radius"}) d[key] = nan;
    d["ignore_q"] = py::tuple();
    return d;
  }
  d["kernel"] = to_string(c.kernel.type);
  d["sigma"] = c.kernel.sigma;
  d["sigma_rbfs"] = c.kernel.sigma_rbfs;
  d["delta"] = c.kernel.delta;
  d["trace_scale"] = c.kernel.trace_scale;
  d["ignore_q"] = py::tuple(py::cast(c.kernel.ignore_q));
  d["lambda"] = c.lambda;
  d["taper_radius"] = c.taper_radius;
  return d;
}

namespace {

// The library's progress hook (FitOptions::progress, CvOptions::progress),
// called on the fitting thread between the cross-validation's kernel
// configurations and at the fit's step boundaries: takes the GIL, lets Python handle signals
// (Ctrl-C: KeyboardInterrupt) and calls the user's callback; a Python
// exception from either stops the fit (`PythonErrorPending`).
ProgressCallback python_progress(const py::object& callback) {
  PyObject* cb = callback.is_none() ? nullptr : callback.ptr();  // kept alive by the caller for the whole fit
  return [cb](int done, int total) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw PythonErrorPending{};
    if (cb == nullptr) return;
    PyObject* r = PyObject_CallFunction(cb, "ii", done, total);
    if (r == nullptr) throw PythonErrorPending{};
    Py_DECREF(r);
  };
}

py::dict cv_dict(const CvRecord& r) {
  py::list params;
  Matrix mse(static_cast<Index>(r.candidates.size()), r.candidates.empty() ? 0 : r.candidates.front().mse.size());
  for (std::size_t c = 0; c < r.candidates.size(); ++c) {
    params.append(to_dict(r.candidates[c].params));
    mse.row(static_cast<Index>(c)) = r.candidates[c].mse.transpose();
  }
  py::dict d;
  d["params"] = params;
  d["mse"] = to_numpy(std::move(mse));
  d["best"] = py::cast(r.best);
  d["folds"] = py::cast(r.folds);
  d["split"] = r.split;
  d["split_reason"] = r.split_reason;
  return d;
}

// One fitted part, as `dynkern fit` prints it: 1-based joints, kernel, what its solver did.
py::dict part_dict(const PartSummary& p) {
  py::list joints;
  for (int j : p.joints) joints.append(j + 1);
  py::dict d;
  d["joints"] = joints;
  d["kernel"] = p.kernel;
  d["rank"] = p.rank();
  d["jitter"] = p.jitter();
  d["description"] = py::cast(p.describe());
  return d;
}

py::tuple fit_entry(const FitSettings& settings, py::handle X, py::handle Y, const py::object& progress) {
  const HeldView x = view_2d(X, "X");
  const HeldView y = view_2d(Y, "Y");
  const ProgressCallback hook = python_progress(progress);
  FitOutcome out = without_gil([&] { return fit(settings, x.view, y.view, hook); });
  py::dict info;
  info["scale_inputs"] = out.scale_inputs;
  info["standardize_targets"] = out.standardize_targets;
  py::list parts;
  for (const PartSummary& p : out.parts) parts.append(part_dict(p));
  info["parts"] = parts;
  if (out.mean_parameters) {
    info["mean_parameters"] = to_numpy(Vector(*out.mean_parameters));
    info["mean_summary"] = out.mean_summary;
  }
  py::object cv = out.cv ? py::object(cv_dict(*out.cv)) : py::none();
  return py::make_tuple(std::make_shared<Model>(std::move(out.model)), cv, info);
}

}  // namespace

void bind_fit(py::module_& m) {
  py::class_<FitSettings>(m, "FitSettings", "The settings of one fit (dynkern.KernelRidge's keywords; internal).")
      .def(py::init<>())
#define DYNKERN_FIELD(name) .def_readwrite(#name, &FitSettings::name)
      DYNKERN_FIELD(kernel) DYNKERN_FIELD(solver) DYNKERN_FIELD(sigma) DYNKERN_FIELD(sigma_rbfs) DYNKERN_FIELD(delta)
      DYNKERN_FIELD(lam) DYNKERN_FIELD(ignore_q_auto) DYNKERN_FIELD(ignore_q) DYNKERN_FIELD(cv) DYNKERN_FIELD(cv_split)
      DYNKERN_FIELD(sigma_grid) DYNKERN_FIELD(sigma_rbfs_grid) DYNKERN_FIELD(delta_grid) DYNKERN_FIELD(lambda_grid)
      DYNKERN_FIELD(sigma_grid_median) DYNKERN_FIELD(scale_inputs) DYNKERN_FIELD(standardize_targets)
      DYNKERN_FIELD(seed) DYNKERN_FIELD(rank) DYNKERN_FIELD(centres) DYNKERN_FIELD(pivot_pool)
      DYNKERN_FIELD(nystrom_formulation) DYNKERN_FIELD(pol_features) DYNKERN_FIELD(taper_radius)
      DYNKERN_FIELD(taper_radius_grid) DYNKERN_FIELD(taper_smoothness) DYNKERN_FIELD(sparse_factorization)
      DYNKERN_FIELD(max_factor_mib) DYNKERN_FIELD(tile_size) DYNKERN_FIELD(cholesky) DYNKERN_FIELD(lambda_path)
      DYNKERN_FIELD(robot) DYNKERN_FIELD(robot_source) DYNKERN_FIELD(mean) DYNKERN_FIELD(mean_terms)
      DYNKERN_FIELD(mean_consistency) DYNKERN_FIELD(mean_prior) DYNKERN_FIELD(mean_fit);
#undef DYNKERN_FIELD
  m.def("_fit", &fit_entry, py::arg("settings"), py::arg("X"), py::arg("Y"), py::arg("progress") = py::none(),
        "Fits `settings` to X (n x 3N) and Y (n x N) without the GIL: (Model, cross-validation record or None, "
        "fit info). Internal: dynkern.KernelRidge.fit is the interface.");
}

}  // namespace dynkern::python
