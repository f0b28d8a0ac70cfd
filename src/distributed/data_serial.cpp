// Builds without DYNKERN_MPI: no HDF5, and never more than one rank.
#include "distributed/data_io.hpp"
#include "dynkern/core/error.hpp"

namespace dynkern::distributed::detail {

namespace {
[[noreturn]] void no_hdf5(const std::string& path) {
  throw InvalidArgument(path + ": HDF5 files need a dynkern built with DYNKERN_MPI (MPI, ScaLAPACK, parallel HDF5)");
}
}  // namespace

LocalDataset read_hdf5(const Communicator&, const std::string& path, TauColumns) { no_hdf5(path); }

void write_hdf5(const Communicator&, const std::string& path, const Dataset&) { no_hdf5(path); }

void write_csv_collective(const Communicator& comm, const std::string& path, const std::vector<std::string>& header,
                          const MatrixCRef& local) {
  if (comm.size() != 1) throw_invalid("communicator size", "1 (a build without DYNKERN_MPI)", std::to_string(comm.size()));
  dynkern::write_csv(path, header, local);
}

}  // namespace dynkern::distributed::detail
