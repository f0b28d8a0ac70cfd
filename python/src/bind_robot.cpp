// Robot (the serial revolute robot model: JSON files, random robots,
// Newton–Euler dynamics) and _simulate (simulated data sets).
#include <memory>
#include <optional>
#include <string>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/robot_file.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/robot_json.hpp"
#include "errors.hpp"
#include "numpy_views.hpp"

namespace dynkern::python {

namespace py = pybind11;

namespace {

using RobotPtr = std::shared_ptr<RobotModel>;

Vector vector_of(py::handle a, const char* name, Index n) { return to_matrix(view_1d(a, name, n).view); }

// Joint-space quantities of a batch: rows of `name` are samples of N values,
// returned transposed (N × n) so that each sample is a contiguous column.
Matrix samples_of(py::handle a, const char* name, int dof) {
  const HeldView v = view_2d(a, name);
  if (v.view.cols != dof) throw_invalid(name, std::to_string(dof) + " columns (one per joint)", std::to_string(v.view.cols));
  return to_matrix(v.view).transpose();
}

// τ = RNEA(q, q̇, q̈) for one sample (1-D arrays) or a batch (rows = samples, no GIL).
py::array rnea_any(const RobotModel& r, py::handle q, py::handle qd, py::handle qdd) {
  const int N = r.dof();
  const py::array qa = py::array::ensure(q);
  if (qa && qa.ndim() == 1) {
    RneaWorkspace ws(r);
    Vector tau(N);
    rnea(r, ws, vector_of(q, "q", N), vector_of(qd, "qd", N), vector_of(qdd, "qdd", N), tau);
    return to_numpy(std::move(tau));
  }
  const Matrix Q = samples_of(q, "q", N), QD = samples_of(qd, "qd", N), QDD = samples_of(qdd, "qdd", N);
  if (QD.cols() != Q.cols() || QDD.cols() != Q.cols()) {
    throw_invalid("qd, qdd", std::to_string(Q.cols()) + " rows each (as q)", std::to_string(QD.cols()) + " and " + std::to_string(QDD.cols()));
  }
  Matrix tau(N, Q.cols());
  without_gil([&] {
    RneaWorkspace ws(r);
    for (Index s = 0; s < Q.cols(); ++s) rnea(r, ws, Q.col(s).data(), QD.col(s).data(), QDD.col(s).data(), tau.col(s).data());
  });
  return to_numpy(Matrix(tau.transpose()));
}

py::dict link_dict(const LinkParameters& l) {
  py::dict d;
  d["a"] = l.a;
  d["alpha"] = l.alpha;
  d["d"] = l.d;
  d["theta_offset"] = l.theta_offset;
  d["mass"] = l.mass;
  d["com"] = to_numpy(Vector(l.com));
  d["inertia"] = to_numpy(Matrix(l.inertia));
  d["viscous"] = l.viscous;
  d["coulomb"] = l.coulomb;
  return d;
}

// A robot file read by `Load` with the chain of base_link / tip_link (None: the reader's default).
template <RobotModel (*Load)(const std::string&, const ChainSelection&)>
RobotPtr load_chain(const std::filesystem::path& path, const std::optional<std::string>& base_link,
                    const std::optional<std::string>& tip_link) {
  return std::make_shared<RobotModel>(Load(path.string(), ChainSelection{base_link.value_or(""), tip_link.value_or("")}));
}

void bind_robot_class(py::module_& m) {
  py::class_<RobotModel, RobotPtr>(m, "Robot",
                                   "A serial chain of revolute joints: standard Denavit-Hartenberg parameters, rigid-body "
                                   "parameters per link, friction per joint, gravity (C++ dynkern::RobotModel; "
                                   "docs/robot.md). Immutable.")
      .def_static("random", [](int dof, std::uint64_t seed) { return std::make_shared<RobotModel>(random_robot(dof, seed)); },
                  py::arg("dof"), py::arg("seed"),
                  "A random robot with `dof` joints and physically feasible parameters; depends only on (dof, seed) "
                  "(the robot of `dynkern simulate --dof N --robot-seed S`).")
      .def_static("from_json", [](const std::filesystem::path& path) { return std::make_shared<RobotModel>(load_robot_json(path.string())); },
                  py::arg("path"), "Reads a robot file (docs/robot.md); OSError if unreadable, ValueError naming the field.")
      .def_static("from_urdf", &load_chain<load_robot_urdf>, py::arg("path"), py::arg("base_link") = py::none(),
                  py::arg("tip_link") = py::none(),
                  "Reads a URDF file: the chain from `base_link` (None: the root link) to `tip_link` (None: the one "
                  "leaf reached through movable joints), as `--robot FILE --base-link --tip-link` (docs/robot.md, "
                  "\"Robot files\"). OSError if unreadable, ValueError for bad content.")
      .def_static("from_file", &load_chain<load_robot>, py::arg("path"), py::arg("base_link") = py::none(),
                  py::arg("tip_link") = py::none(),
                  "Reads a robot file of either format, dynkern JSON or URDF (told apart by content), as `--robot` "
                  "does; base_link / tip_link select a URDF chain (ValueError for a JSON file).")
      .def_static("from_json_text",
                  [](const std::string& text, const std::string& source) {
                    return std::make_shared<RobotModel>(parse_robot_json(text, source));
                  },
                  py::arg("text"), py::arg("source") = "robot json", "Parses a robot from JSON text.")
      .def("to_json", [](const RobotModel& r) { return robot_to_json(r); }, "The robot file's text (round-trips bit for bit).")
      .def("save_json", [](const RobotModel& r, const std::filesystem::path& path) { save_robot_json(path.string(), r); }, py::arg("path"),
           "Writes the robot file atomically.")
      .def_property_readonly("dof", &RobotModel::dof, "N, the number of joints.")
      .def_property_readonly("gravity", [](const RobotModel& r) { return to_numpy(Vector(r.gravity())); },
                             "Gravity in the base frame (m/s^2).")
      .def_property_readonly("torque_scale", [](const RobotModel& r) -> py::object {
            if (!r.has_torque_scale()) return py::none();
            return to_numpy(Vector(Eigen::Map<const Vector>(r.torque_scale().data(), r.dof())));
          }, "Per-joint torque scale (N m) of normalised data sets, or None.")
      .def_property_readonly("links", [](const RobotModel& r) {
            py::list out;
            for (const LinkParameters& l : r.links()) out.append(link_dict(l));
            return out;
          }, "The links' parameters (SI units), joint 1 first, as dicts.")
      .def("rnea", &rnea_any, py::arg("q"), py::arg("qd"), py::arg("qdd"),
           "Rigid-body joint torques tau = M(q) qdd + C(q, qd) qd + g(q) (N m, no friction) by recursive Newton-Euler. "
           "1-D arrays of N values give N torques; 2-D arrays (rows = samples) give one row of torques per sample.")
      .def("mass_matrix", [](const RobotModel& r, py::handle q) {
            RneaWorkspace ws(r);
            Matrix M(r.dof(), r.dof());
            mass_matrix(r, ws, vector_of(q, "q", r.dof()), M);
            return to_numpy(std::move(M));
          }, py::arg("q"), "The joint-space mass matrix M(q) (N x N, kg m^2).")
      .def("gravity_torques", [](const RobotModel& r, py::handle q) {
            RneaWorkspace ws(r);
            Vector tau(r.dof());
            gravity_torques(r, ws, vector_of(q, "q", r.dof()), tau);
            return to_numpy(std::move(tau));
          }, py::arg("q"), "Gravity torques g(q) (N m).")
      .def("friction_torques", [](const RobotModel& r, py::handle qd) {
            Vector tau = Vector::Zero(r.dof());
            add_friction_torques(r, vector_of(qd, "qd", r.dof()), tau);
            return to_numpy(std::move(tau));
          }, py::arg("qd"), "Friction torques b_i qd_i + c_i sign(qd_i) (N m).")
      .def(py::pickle([](const RobotModel& r) { return robot_to_json(r); },
                      [](const std::string& text) { return std::make_shared<RobotModel>(parse_robot_json(text, "pickled robot")); }))
      .def("__repr__", [](const RobotModel& r) { return "<dynkern.Robot N=" + std::to_string(r.dof()) + ">"; });
}

Range range_of(const std::pair<double, double>& r, const char* name) {
  Range out{r.first, r.second};
  out.validate(name, false);
  return out;
}

py::dict simulate_entry(const RobotPtr& robot, Index n, std::uint64_t seed, bool friction, bool normalize, double noise,
                        const std::pair<double, double>& q, const std::pair<double, double>& qd,
                        const std::pair<double, double>& qdd, bool trajectory, int harmonics,
                        const std::pair<double, double>& band, double rate, int count) {
  StateSampling sampling;
  sampling.q = range_of(q, "q_range");
  sampling.qd = range_of(qd, "qd_range");
  sampling.qdd = range_of(qdd, "qdd_range");
  if (trajectory) {
    sampling.mode = SamplingMode::Trajectory;
    sampling.trajectory.harmonics = harmonics;
    sampling.trajectory.band = {band.first, band.second};
    sampling.trajectory.rate = rate;
    sampling.trajectory.count = count;
  }
  SimulationOptions options;
  options.friction = friction;
  options.normalize = normalize;
  options.noise = noise;
  SimulatedData sim = without_gil([&] { return simulate(*robot, n, seed, sampling, options); });
  // The robot with the scale of these data, as `dynkern simulate --robot-out` writes it.
  auto scaled = std::make_shared<RobotModel>(*robot);
  if (normalize && !sim.scale_from_robot) scaled->set_torque_scale(sim.torque_scale, friction);
  py::dict d;
  d["X"] = to_numpy(std::move(sim.data.X));
  d["tau"] = to_numpy(std::move(sim.data.tau));
  d["clean_tau"] = to_numpy(std::move(sim.clean_tau));
  d["torque_scale"] = sim.torque_scale.empty() ? py::object(py::none()) : py::object(py::cast(sim.torque_scale));
  d["scale_from_robot"] = sim.scale_from_robot;
  d["robot"] = RobotPtr(std::move(scaled));
  return d;
}

}  // namespace

void bind_robot(py::module_& m) {
  bind_robot_class(m);
  m.def("_simulate", &simulate_entry, py::arg("robot"), py::arg("n"), py::arg("seed"), py::arg("friction"),
        py::arg("normalize"), py::arg("noise"), py::arg("q_range"), py::arg("qd_range"), py::arg("qdd_range"),
        py::arg("trajectory"), py::arg("harmonics"), py::arg("band"), py::arg("rate"), py::arg("count"),
        "Simulated data set (internal: dynkern.simulate is the interface).");
}

}  // namespace dynkern::python
