#pragma once
// The MPI communicator (private; builds with DYNKERN_MPI only). Other
// distributed code (parallel HDF5, ScaLAPACK) reaches the MPI_Comm through
// `mpi_handle`.

#include <mpi.h>

#include "dynkern/distributed/communicator.hpp"

namespace dynkern::distributed::detail {

class MpiCommunicator final : public Communicator {
 public:
  explicit MpiCommunicator(MPI_Comm comm);

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum(double* values, std::size_t count) const override;
  void sum(std::int64_t* values, std::size_t count) const override;
  void max(double* values, std::size_t count) const override;
  void broadcast(void* data, std::size_t bytes, int root) const override;
  std::vector<double> gather(const double* values, std::size_t count,
                             std::vector<std::size_t>* counts) const override;
  std::vector<std::int64_t> gather(std::int64_t value) const override;
  std::vector<std::string> gather(const std::string& text) const override;
  void barrier() const override;
  void check(std::exception_ptr error) const override;

  MPI_Comm handle() const { return comm_; }

 private:
  MPI_Comm comm_;
  int rank_ = 0;
  int size_ = 1;
};

/// The MPI communicator behind `comm`, or nullptr for `self()` (and any
/// other non-MPI implementation).
const MpiCommunicator* as_mpi(const Communicator& comm);

}  // namespace dynkern::distributed::detail
