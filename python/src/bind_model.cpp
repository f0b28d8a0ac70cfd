// Model, load_model and Predictor.
#include <memory>
#include <string>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/model/predictor.hpp"
#include "errors.hpp"
#include "model_bytes.hpp"
#include "numpy_views.hpp"

namespace dynkern::python {

namespace py = pybind11;

namespace {

using ModelPtr = std::shared_ptr<Model>;

py::object optional_array(const Vector& v) {
  if (v.size() == 0) return py::none();
  return to_numpy(Vector(v));
}

Matrix predict(const Model& model, const HeldView& x, Index tile_size) {
  TileOptions tiles;
  tiles.tile_size = tile_size;
  // Fortran and C order are read in place (Model::predict, Model::predict_row_major), anything else copied once.
  return without_gil([&] {
    return with_either_order(
        x.view, [&](const MatrixCRef& X) { return model.predict(X, tiles); },
        [&](const RowMatrixCRef& X) { return model.predict_row_major(X, tiles); });
  });
}

ModelPtr from_bytes(const py::bytes& bytes, const std::string& source) {
  const std::string_view data = bytes;  // parse without the GIL: the bytes object is kept alive by the caller
  return without_gil([&] { return std::make_shared<Model>(parse_model(data, source)); });
}

void bind_model_class(py::module_& m) {
  py::class_<Model, ModelPtr>(m, "Model",
                              "A fitted inverse-dynamics model (C++ dynkern::Model): input scaling, parts covering every "
                              "joint once, target scaling. Immutable. The same files as the dynkern CLI (.dkm, "
                              "docs/model-format.md); pickles through those bytes.")
      .def_property_readonly("dof", [](const Model& md) { return md.dof; },
                             "N, the number of joints (outputs); general data: k, the number of outputs.")
      .def_property_readonly("inputs", [](const Model& md) { return md.inputs; },
                             "General data (SPEC 9, rbf): d, the input columns; 0 for a robot model (3N inputs).")
      .def_property_readonly("n_features_in", &Model::input_count, "The input columns: 3N, or d on general data.")
      .def_property_readonly("solver", [](const Model& md) { return md.solver; },
                             "How the model was fitted: 'exact', 'nystrom', 'rff' or 'sparse-lowrank'.")
      .def_property_readonly("info_json", [](const Model& md) { return md.info_json; },
                             "The record of how the model was chosen (JSON text; cross-validation choices).")
      .def_property_readonly("joints", [](const Model& md) {
            py::list out;
            for (const JointChoice& c : joint_choices(md)) out.append(to_dict(c));
            return out;
          }, "Per joint, the hyper-parameters of the part predicting it (a list of dicts).")
      .def_property_readonly("centre_count", &Model::centre_count, "Stored expansion centres over all parts.")
      .def_property_readonly("feature_count", &Model::feature_count, "Features over all random-feature parts.")
      .def_property_readonly("input_divisor", [](const Model& md) { return optional_array(md.input.divisor); },
                             "Input scaling (x / divisor per column), or None.")
      .def_property_readonly("target_offset", [](const Model& md) { return optional_array(md.target.offset); },
                             "Target scaling tau = offset + scale * f(x), or None.")
      .def_property_readonly("target_scale", [](const Model& md) { return optional_array(md.target.scale); },
                             "Target scaling tau = offset + scale * f(x), or None.")
      .def("predict", [](const Model& md, py::handle X, Index tile_size) { return to_numpy(predict(md, view_2d(X, "X"), tile_size)); },
           py::arg("X"), py::arg("tile_size") = 128,
           "Predicted torques (n x N) for the rows of X (n x 3N raw inputs q, qd, qdd; general data: n x k outputs for "
           "n x d inputs). Parallel over tiles, "
           "without the GIL. ValueError for a wrong column count or a non-finite input (naming the row). "
           "X is read in place when it is float64 in Fortran or C order (or a block of such an array).")
      .def("save", [](const Model& md, const std::filesystem::path& path) { save_model(path.string(), md); }, py::arg("path"),
           "Writes the model file atomically (temporary file + rename): the CLI's and C++'s load_model read it. "
           "OSError when it cannot be written.")
      .def("to_bytes", [](const Model& md) { return py::bytes(model_bytes(md)); },
           "The bytes of the model file, exactly as save() writes them.")
      .def_static("from_bytes", &from_bytes, py::arg("data"), py::arg("source") = "bytes",
                  "The model held in the bytes of a model file; ValueError (naming `source`) when they are not one.")
      .def(py::pickle([](const Model& md) { return py::bytes(model_bytes(md)); },
                      [](const py::bytes& b) { return from_bytes(b, "pickled model"); }))
      .def("__repr__", [](const Model& md) {
        const std::string shape = md.inputs > 0 ? "d=" + std::to_string(md.inputs) + " k=" + std::to_string(md.dof)
                                                : "N=" + std::to_string(md.dof);
        return "<dynkern.Model " + shape + " solver='" + md.solver + "' centres=" +
               std::to_string(md.centre_count()) + ">";
      });
  m.def("load_model", [](const std::filesystem::path& path) { return std::make_shared<Model>(load_model(path.string())); },
        py::arg("path"),
        "Reads and validates a model file (.dkm, written by the CLI, C++ or Model.save). OSError when it cannot be "
        "read; ValueError (one line naming the file and the problem) when it is not a valid dynkern model.");
}

// Status of Predictor::predict → exception; `x` had the right size.
[[noreturn]] void predictor_failure(Status s, Index n) {
  if (s == Status::InvalidInput) throw_invalid("x", std::to_string(n) + " finite values", "NaN or Inf");
  throw_numerical(s, "the prediction overflowed for this input (tau not written)");
}

using SampleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// The values of one sample: in place when x is a contiguous, aligned float64 1-D array of n values
// (checked field by field: pybind11's converting caster alone costs about 1 us per call), else
// through one conversion kept in `converted`.
const double* sample_values(py::handle x, Index n, py::object& converted) {
  if (py::isinstance<py::array>(x)) {
    const auto a = py::reinterpret_borrow<py::array>(x);
    if (a.ndim() == 1 && a.shape(0) == n && a.strides(0) == sizeof(double) && a.itemsize() == sizeof(double) &&
        a.dtype().kind() == 'f' && a.dtype().byteorder() != '>' &&
        reinterpret_cast<std::uintptr_t>(a.data()) % alignof(double) == 0) {
      return static_cast<const double*>(a.data());
    }
  }
  const SampleArray c = SampleArray::ensure(x);
  if (!c) throw py::error_already_set();
  if (c.ndim() != 1 || c.shape(0) != n) {
    throw_invalid("x", "a 1-D array of " + std::to_string(n) + " values" + (n % 3 == 0 ? " (q, qd, qdd)" : ""),
                  "shape " + shape_text(c));
  }
  converted = c;
  return c.data();
}

// Predictor.predict: the thinnest path from Python to Predictor::predict.
py::object predict_one(Predictor& p, py::handle x, py::handle out) {
  py::object converted;
  const double* values = sample_values(x, p.input_size(), converted);
  py::array_t<double> tau;
  if (out.is_none()) {
    tau = py::array_t<double>(p.dof());
  } else {
    if (!py::isinstance<py::array_t<double>>(out)) {
      throw_invalid("out", "a writable contiguous float64 array of " + std::to_string(p.dof()) + " values", "another array");
    }
    tau = py::reinterpret_borrow<py::array_t<double>>(out);
    if (tau.ndim() != 1 || tau.shape(0) != p.dof() || !(tau.flags() & py::array::c_style) || !tau.writeable()) {
      throw_invalid("out", "a writable contiguous float64 array of " + std::to_string(p.dof()) + " values", "another array");
    }
  }
  const Status s = p.predict(values, tau.mutable_data());
  if (s != Status::Successful) predictor_failure(s, p.input_size());
  return tau;
}

void bind_predictor(py::module_& m) {
  py::class_<Predictor>(m, "Predictor",
                        "One-sample prediction for real-time use (C++ dynkern::Predictor): set up once, then predict() "
                        "allocates nothing in C++, takes no lock and runs on the calling thread alone, in a time fixed "
                        "by the model. One Predictor per thread. predict() keeps the GIL (a few microseconds).")
      .def(py::init([](const ModelPtr& model) { return std::make_unique<Predictor>(*model); }), py::arg("model"),
           "Prepares a predictor for `model` (copies what prediction needs).")
      .def_property_readonly("dof", &Predictor::dof, "N, the number of joints.")
      .def_property_readonly("input_size", &Predictor::input_size, "3N (general data: d), the values of one sample.")
      .def_property_readonly("centre_count", &Predictor::centre_count, "Expansion centres (padded to SIMD blocks).")
      .def_property_readonly("feature_count", &Predictor::feature_count, "Random/explicit features.")
      .def_property_readonly("memory_bytes", &Predictor::memory_bytes, "Bytes the predictor holds.")
      .def("predict", &predict_one, py::arg("x"), py::arg("out") = py::none(),
          "The N torques of one sample x = (q, qd, qdd) (3N values). With `out` (a float64 array of N values; pass it "
          "positionally: matching the keyword costs about a microsecond) the "
          "result is written there and `out` returned. ValueError for a wrong size or a NaN/Inf input; "
          "NumericalError when the output overflows.");
}

}  // namespace

void bind_model(py::module_& m) {
  bind_model_class(m);
  bind_predictor(m);
}

}  // namespace dynkern::python
