// gram (kernel matrices from the tile engine) and the thread setting.
#include <optional>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/tiles/gram.hpp"
#include "errors.hpp"
#include "numpy_views.hpp"

namespace dynkern::python {

namespace py = pybind11;

namespace {

struct GramParams {
  std::string kernel;
  double sigma = 1.0;
  double sigma_rbfs = 1.0;
  double delta = 0.5;
  std::vector<int> ignore_q;
  std::optional<double> trace_scale;
  Index tile_size = 128;
};

// The robot layout (3N columns), or for rbf general data of any width d (SPEC §9).
void set_layout(KernelParams& kp, const StridedView& X) {
  if (X.cols >= 3 && X.cols % 3 == 0) {
    kp.dof = static_cast<int>(X.cols / 3);
  } else if (kp.type == KernelType::Rbf && X.cols >= 1) {
    kp.inputs = static_cast<int>(X.cols);
  } else {
    throw_invalid("X", "3N columns (q, qd, qdd of N joints; kernel='rbf' takes any number)",
                  std::to_string(X.cols) + " columns");
  }
}

Matrix gram_of(const GramParams& p, const StridedView& X, const StridedView* Y) {
  KernelParams kp;
  kp.type = parse_kernel_type(p.kernel);
  set_layout(kp, X);
  if (Y != nullptr && Y->cols != X.cols) throw_invalid("Y", std::to_string(X.cols) + " columns (as X)", std::to_string(Y->cols));
  kp.sigma = p.sigma;
  kp.sigma_rbfs = p.sigma_rbfs;
  kp.delta = p.delta;
  kp.ignore_q = p.ignore_q;
  if (p.trace_scale) kp.trace_scale = *p.trace_scale;
  TileOptions tiles;
  tiles.tile_size = p.tile_size;
  tiles.validate();
  Kernel kernel(kp);
  const PointSet x = with_column_major(X, [&](const MatrixCRef& m) { return kernel.prepare(m); });
  // mkl's trace scale n / tr K_pol comes from X (the training side) unless given, as a fitted model's does.
  if (kp.type == KernelType::Mkl && !p.trace_scale) kernel = kernel.fitted_to(x);
  if (Y == nullptr) return gram_symmetric(kernel, x, tiles);
  const PointSet y = with_column_major(*Y, [&](const MatrixCRef& m) { return kernel.prepare(m); });
  return gram_cross(kernel, x, y, tiles);
}

py::array gram_entry(const std::string& kernel, py::handle X, py::handle Y, double sigma, double sigma_rbfs, double delta,
                     const std::vector<int>& ignore_q, std::optional<double> trace_scale, Index tile_size) {
  const GramParams p{kernel, sigma, sigma_rbfs, delta, ignore_q, trace_scale, tile_size};
  const HeldView x = view_2d(X, "X");
  std::optional<HeldView> y;
  if (!Y.is_none()) y = view_2d(Y, "Y");
  return to_numpy(without_gil([&] { return gram_of(p, x.view, y ? &y->view : nullptr); }));
}

}  // namespace

void bind_kernels(py::module_& m) {
  m.def("gram", &gram_entry, py::arg("kernel"), py::arg("X"), py::arg("Y") = py::none(), py::kw_only(),
        py::arg("sigma") = 1.0, py::arg("sigma_rbfs") = 1.0, py::arg("delta") = 0.5,
        py::arg("ignore_q") = std::vector<int>{}, py::arg("trace_scale") = py::none(), py::arg("tile_size") = 128,
        "The kernel matrix K(X, X) (n x n, exactly symmetric) or K(X, Y) (n x m) of one of the paper's kernels "
        "(SPEC 2: 'pol', 'rbf', 'rbfs', 'mkl'), computed by the tile engine in parallel without the GIL; bitwise the "
        "same at any thread count. X, Y: rows of 3N inputs (q, qd, qdd); for 'rbf', rows of any d values (general "
        "data). sigma: pol's, rbf's or rbfs's sigma (mkl: "
        "pol's); sigma_rbfs, delta: mkl's; ignore_q: 1-based joints whose angle is ignored; trace_scale: mkl's "
        "n / tr K_pol (default: computed on X, as fitting does). ValueError for invalid parameters or shapes.");
  m.def("set_num_threads", &set_num_threads, py::arg("threads"),
        "Sets the threads of dynkern's parallel regions (OpenMP, for calls made from this thread) and of OpenBLAS "
        "(process-wide); threads <= 0 restores the default (all cores). Results do not depend on it.");
  m.def("num_threads", &num_threads, "The number of threads dynkern's parallel regions use from this thread.");
}

}  // namespace dynkern::python
