#pragma once
/// \file
/// Processes that share one computation (docs/distributed.md): the MPI-free
/// face of dynkern's distributed runs. A `Communicator` is either this
/// process alone (`self()`, every build) or MPI_COMM_WORLD (`world()` while a
/// `Session` is active in a build with DYNKERN_MPI). MPI itself stays inside
/// the library: no MPI header is needed to use this one.
///
/// Collective calls (every member function except `rank` and `size`) must be
/// made by every process of the communicator in the same order. An exception
/// on one process must therefore not skip a collective call on the others:
/// wrap each process's own work in `run`, which ends with `check`, the
/// agreement on whether any process failed.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "dynkern/core/types.hpp"

namespace dynkern::distributed {

/// True when dynkern was built with DYNKERN_MPI (MPI, ScaLAPACK, parallel HDF5).
bool available();

/// True when this process was started by an MPI launcher: mpirun/mpiexec
/// (OpenMPI: OMPI_COMM_WORLD_SIZE), a PMIx launcher (PMIX_RANK, e.g. Slurm's
/// `srun --mpi=pmix`) or a PMI one (PMI_SIZE). Reads the environment only.
bool launched();

/// A group of processes (ranks 0 … size−1) and its collective operations.
/// Implementations: `self()` (one process) and, in builds with DYNKERN_MPI,
/// MPI_COMM_WORLD (`world()`).
class Communicator {
 public:
  virtual ~Communicator() = default;

  /// This process's rank in [0, size()).
  virtual int rank() const = 0;
  /// Number of processes P ≥ 1.
  virtual int size() const = 0;

  /// values[i] ← Σ_r values_r[i] over the ranks r, on every rank, summed
  /// left to right in ascending rank order: (((v_0 + v_1) + v_2) + …). The
  /// order is fixed, so the result is bitwise the same in every run with the
  /// same P (MPI_Allreduce does not promise an order) and identical on every
  /// rank; with P = 1 the values are left untouched. Moves about 2·count
  /// doubles per rank (a reduce-scatter and an allgather, in pieces of at
  /// most 4 Mi doubles), or P·count for short arrays.
  virtual void sum(double* values, std::size_t count) const = 0;
  /// values[i] ← Σ_r values_r[i] (exact: integer sums), on every rank.
  virtual void sum(std::int64_t* values, std::size_t count) const = 0;
  /// values[i] ← max_r values_r[i] on every rank (NaN propagates).
  virtual void max(double* values, std::size_t count) const = 0;
  /// Copies `bytes` bytes at `data` from rank `root` to every rank.
  virtual void broadcast(void* data, std::size_t bytes, int root) const = 0;
  /// The concatenation, in rank order, of every rank's `count` values at
  /// `values` (the counts may differ), on every rank. With `counts` not
  /// null, counts->at(r) is rank r's count.
  virtual std::vector<double> gather(const double* values, std::size_t count,
                                     std::vector<std::size_t>* counts = nullptr) const = 0;
  /// One value from every rank, in rank order, on every rank.
  virtual std::vector<std::int64_t> gather(std::int64_t value) const = 0;
  /// Every rank's text, in rank order, on every rank.
  virtual std::vector<std::string> gather(const std::string& text) const = 0;
  /// Waits until every rank has called it.
  virtual void barrier() const = 0;

  /// The error agreement that ends every collective step. Every rank calls
  /// it with its own outcome (null: success). When no rank failed it
  /// returns. Otherwise every rank throws the error of the lowest failing
  /// rank — the same kind (`DataError`, `InvalidArgument`, `IoError`,
  /// `std::invalid_argument`, otherwise `std::runtime_error`) and the same
  /// one-line message on every rank — marked as `AgreedError`. With P = 1
  /// the error itself is rethrown (unmarked).
  virtual void check(std::exception_ptr error) const = 0;

  /// Runs `work` on this rank, then `check` with its exception (if any):
  /// every rank returns, or every rank throws the lowest failing rank's
  /// error. `work` itself must not make collective calls that another rank
  /// could skip by throwing.
  template <class Work>
  void run(Work&& work) const {
    std::exception_ptr error;
    try {
      work();
    } catch (...) {
      error = std::current_exception();
    }
    check(error);
  }
};

/// Base of the exceptions `Communicator::check` throws on every rank (next to
/// the error's own kind, e.g. `DataError`): the failure was agreed, so every
/// rank is leaving the collective computation together and none waits.
class AgreedError {
 public:
  explicit AgreedError(int origin) : origin_(origin) {}
  virtual ~AgreedError() = default;
  /// The rank whose error it is.
  int origin() const { return origin_; }

 private:
  int origin_;
};

/// This process alone (rank 0 of 1): collective calls are local no-ops.
const Communicator& self();

/// MPI_COMM_WORLD while a `Session` with MPI is active, otherwise `self()`.
const Communicator& world();

/// Initialises MPI for the lifetime of the object when `available()` and
/// `launched()` (MPI_Init_thread with MPI_THREAD_FUNNELED: only the thread
/// that created the session calls MPI; OpenMP threads compute), and
/// finalizes it on destruction. Otherwise it does nothing and `world()`
/// stays `self()`. At most one session per process.
class Session {
 public:
  /// `argc`/`argv` as given to main (MPI may read them).
  Session(int* argc, char*** argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  /// True when MPI was initialised by this session.
  bool active() const { return active_; }

 private:
  bool active_ = false;
};

/// Ends every process of `world()` with exit code `code` (MPI_Abort), for
/// an error that not every rank saw; with one process, std::exit(code).
[[noreturn]] void abort_all(int code);

/// This process's rows of a data set spread over the processes of `comm`:
/// global rows [first, first + count) of `total`. Ranks hold consecutive
/// ranges in rank order (rank 0 the first rows); a rank may hold none.
struct Partition {
  const Communicator* comm = nullptr;  ///< never null in a valid partition
  Index first = 0;                     ///< global index of this rank's first row
  Index count = 0;                     ///< rows on this rank (≥ 0)
  Index total = 0;                     ///< rows over all ranks

  /// The whole data set on this process alone (comm = self()).
  static Partition local(Index rows);
  /// Collective: throws `InvalidArgument` (agreed) unless the ranks' ranges
  /// are consecutive in rank order and add up to `total`.
  void validate() const;
  /// True when `row` (global) is on this rank.
  bool owns(Index row) const { return row >= first && row < first + count; }
};

/// The even split of `total` rows: rank r holds [⌊r·total/P⌋, ⌊(r+1)·total/P⌋).
Partition even_partition(const Communicator& comm, Index total);

/// Collective: the partition of `count` local rows per rank, in rank order.
Partition partition_of(const Communicator& comm, Index count);

/// Collective: rows `global_rows` (indices into the whole data set, each in
/// [0, rows.total), repeats allowed) of a matrix spread over the ranks as
/// `rows` says (`local`: this rank's rows.count rows), in the order asked,
/// on every rank — exact copies. Every rank passes the same `global_rows`
/// and the same column count. Moves |global_rows|·(cols + 1) doubles.
/// Throws `InvalidArgument` (agreed) for an index out of range.
Matrix gather_rows(const Partition& rows, const MatrixCRef& local, const std::vector<Index>& global_rows);

}  // namespace dynkern::distributed
