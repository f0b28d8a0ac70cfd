// Builds without DYNKERN_MPI: no ScaLAPACK (and no communicator it could run on).
#include "distributed/scalapack.hpp"

namespace dynkern::distributed::detail {

namespace {
[[noreturn]] void no_scalapack() {
  throw InvalidArgument("distributed solves need a dynkern built with DYNKERN_MPI (MPI, ScaLAPACK, parallel HDF5)");
}
}  // namespace

bool scalapack_available(const Communicator&) { return false; }

ExactFit fit_exact_scalapack(const Partition&, const Kernel&, const PointSet&, const MatrixCRef&,
                             const std::vector<double>&, const ExactOptions&, ScalapackTimes*) {
  no_scalapack();
}

dynkern::detail::FeatureRidge::Solution solve_ridge_scalapack(const Communicator&, const Matrix&, const Matrix&,
                                                              const std::vector<double>&) {
  no_scalapack();
}

}  // namespace dynkern::distributed::detail
