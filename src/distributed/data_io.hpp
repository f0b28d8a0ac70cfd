#pragma once
// The parts of dynkern/distributed/data.hpp that need MPI-IO or HDF5
// (private): data_mpi.cpp in builds with DYNKERN_MPI, data_serial.cpp (which
// refuses HDF5 and never sees more than one rank) otherwise.

#include <string>
#include <vector>

#include "dynkern/distributed/data.hpp"

namespace dynkern::distributed::detail {

/// This rank's rows of an HDF5 data set (the even split). Collective.
LocalDataset read_hdf5(const Communicator& comm, const std::string& path, TauColumns tau);

/// Writes every rank's rows, in rank order, as an HDF5 data set, atomically. Collective.
void write_hdf5(const Communicator& comm, const std::string& path, const Dataset& local);

/// Writes every rank's rows under `header` as one CSV file, each rank its own
/// byte range (MPI-IO), atomically. Collective; for P > 1.
void write_csv_collective(const Communicator& comm, const std::string& path, const std::vector<std::string>& header,
                          const MatrixCRef& local);

}  // namespace dynkern::distributed::detail
