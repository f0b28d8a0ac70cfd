// HDF5 data sets (serial or collective parallel I/O) and the collective CSV
// writer (MPI-IO), for builds with DYNKERN_MPI.
//
// Collective HDF5 calls (file open/close, dataset create/open/read/write)
// must be made by every rank in the same order, so each step's own work runs
// inside Communicator::run and the handles live outside it: an error ends
// the step on every rank, and the handles are closed by every rank together
// while the agreed exception unwinds.
#include <hdf5.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <string>

#include "distributed/data_io.hpp"
#include "distributed/mpi_communicator.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"
#include "io/csv_lines.hpp"

namespace dynkern::distributed::detail {

namespace {

constexpr std::array<const char*, 4> kNames = {"q", "qd", "qdd", "tau"};

// An HDF5 identifier closed by `close` on destruction.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), close_(closer) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
    return *this;
  }
  ~Handle() { reset(); }
  void reset() { (void)close(); }
  // Closes now; the result of the close call (0 when there was nothing to close).
  herr_t close() {
    const herr_t status = id_ >= 0 && close_ != nullptr ? close_(id_) : 0;
    id_ = -1;
    return status;
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// HDF5 prints its error stack to stderr by default: dynkern reports errors itself.
void quiet_hdf5() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

// File access and transfer properties: MPI-IO with collective transfers for
// an MPI communicator, HDF5's default (POSIX) driver for `self()`.
Handle file_access(const Communicator& comm) {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (const MpiCommunicator* mpi = as_mpi(comm)) H5Pset_fapl_mpio(fapl.get(), mpi->handle(), MPI_INFO_NULL);
  return fapl;
}

Handle transfer(const Communicator& comm) {
  Handle dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  if (as_mpi(comm) != nullptr) H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE);
  return dxpl;
}

// Selects rows [first, first + count) × all `cols` columns of a 2-D file
// space and returns the matching memory space (none selected for count 0).
Handle select_rows(hid_t file_space, Index first, Index count, Index cols) {
  const std::array<hsize_t, 2> mem_dims = {static_cast<hsize_t>(std::max<Index>(count, 1)), static_cast<hsize_t>(cols)};
  Handle mem(H5Screate_simple(2, mem_dims.data(), nullptr), H5Sclose);
  if (count == 0) {
    H5Sselect_none(file_space);
    H5Sselect_none(mem.get());
    return mem;
  }
  const std::array<hsize_t, 2> start = {static_cast<hsize_t>(first), 0};
  const std::array<hsize_t, 2> size = {static_cast<hsize_t>(count), static_cast<hsize_t>(cols)};
  H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, size.data(), nullptr);
  return mem;
}

// Row-major count × cols ↔ columns [c0, c0 + cols) of a column-major matrix.
void row_major_into(const std::vector<double>& in, Index cols, Matrix& m, Index c0) {
  for (Index i = 0; i < m.rows(); ++i) {
    for (Index j = 0; j < cols; ++j) m(i, c0 + j) = in[static_cast<std::size_t>(i * cols + j)];
  }
}

std::vector<double> row_major_from(const Matrix& m, Index c0, Index cols) {
  std::vector<double> out(static_cast<std::size_t>(m.rows() * cols));
  for (Index i = 0; i < m.rows(); ++i) {
    for (Index j = 0; j < cols; ++j) out[static_cast<std::size_t>(i * cols + j)] = m(i, c0 + j);
  }
  return out;
}

// The shape (n, N) of a 2-D numeric dataset; throws DataError otherwise.
std::array<Index, 2> dataset_shape(hid_t dataset, const std::string& path, const char* name) {
  Handle space(H5Dget_space(dataset), H5Sclose);
  Handle type(H5Dget_type(dataset), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) {
    throw DataError(path + ": dataset '" + name + "' is not numeric");
  }
  if (H5Sget_simple_extent_ndims(space.get()) != 2) {
    throw DataError(path + ": dataset '" + name + "': expected 2 dimensions (n x N), got " +
                    std::to_string(H5Sget_simple_extent_ndims(space.get())));
  }
  std::array<hsize_t, 2> dims{};
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return {static_cast<Index>(dims[0]), static_cast<Index>(dims[1])};
}

// A temporary name beside `path`, chosen by rank 0 and known to every rank,
// renamed over `path` by rank 0 on `commit` and removed otherwise.
class CollectiveOutput {
 public:
  CollectiveOutput(const Communicator& comm, const std::string& path) : comm_(comm), path_(path) {
    static std::atomic<unsigned> counter{0};
    std::string name = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    std::int64_t length = static_cast<std::int64_t>(name.size());
    comm.broadcast(&length, sizeof length, 0);
    name.resize(static_cast<std::size_t>(length));
    comm.broadcast(name.data(), name.size(), 0);
    temp_ = name;
  }
  ~CollectiveOutput() {
    if (!committed_ && comm_.rank() == 0) std::remove(temp_.c_str());
  }
  CollectiveOutput(const CollectiveOutput&) = delete;
  CollectiveOutput& operator=(const CollectiveOutput&) = delete;
  const std::string& temp() const { return temp_; }
  // Collective: every rank has closed the file.
  void commit() {
    comm_.run([&] {
      if (comm_.rank() == 0 && std::rename(temp_.c_str(), path_.c_str()) != 0) {
        throw IoError("cannot write '" + path_ + "': cannot rename the temporary file");
      }
    });
    committed_ = true;
  }

 private:
  const Communicator& comm_;
  std::string path_;
  std::string temp_;
  bool committed_ = false;
};

// Throws (agreed) unless every rank has the same dof and tau presence.
void check_same_layout(const Communicator& comm, const Dataset& local) {
  const std::vector<std::int64_t> dofs = comm.gather(local.dof);
  const std::vector<std::int64_t> taus = comm.gather(local.has_tau() ? 1 : 0);
  comm.run([&] {
    if (local.dof < 1 || local.X.cols() != 3 * local.dof ||
        (local.has_tau() && (local.tau.rows() != local.X.rows() || local.tau.cols() != local.dof))) {
      throw_invalid("Dataset sizes", "N >= 1, X n x 3N and tau n x N or none",
                    "N = " + std::to_string(local.dof) + ", X " + std::to_string(local.X.rows()) + " x " +
                        std::to_string(local.X.cols()));
    }
    for (std::size_t r = 0; r < dofs.size(); ++r) {
      if (dofs[r] != dofs[0] || taus[r] != taus[0]) {
        throw_invalid("data set of rank " + std::to_string(r), "the same N and tau columns as rank 0",
                      "N = " + std::to_string(dofs[r]) + (taus[r] != 0 ? " with" : " without") + " tau");
      }
    }
  });
}

// The first non-finite value of this rank's rows: DataError naming the
// dataset, the global row and the column (0-based).
void check_finite(const Dataset& d, const Partition& rows, const std::string& path) {
  const int N = d.dof;
  for (Index i = 0; i < d.size(); ++i) {
    for (int k = 0; k < (d.has_tau() ? 4 : 3); ++k) {
      for (int j = 0; j < N; ++j) {
        const double v = k < 3 ? d.X(i, k * N + j) : d.tau(i, j);
        if (!std::isfinite(v)) {
          throw DataError(path + ": dataset '" + kNames[static_cast<std::size_t>(k)] + "', row " +
                          std::to_string(rows.first + i) + ", column " + std::to_string(j) + ": " +
                          (std::isnan(v) ? "NaN" : "infinite value") + " is not allowed");
        }
      }
    }
  }
}

}  // namespace

LocalDataset read_hdf5(const Communicator& comm, const std::string& path, TauColumns tau) {
  quiet_hdf5();
  comm.run([&] {
    if (::access(path.c_str(), R_OK) != 0) throw IoError("cannot read '" + path + "': no such readable file");
  });
  Handle file;
  {
    const Handle fapl = file_access(comm);
    file = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);  // collective
  }
  comm.run([&] {
    if (!file.valid()) throw IoError("cannot read '" + path + "': not an HDF5 file");
  });
  std::array<Handle, 4> sets;
  Index n = -1;
  int dof = 0;
  comm.run([&] {
    for (std::size_t k = 0; k < kNames.size(); ++k) {
      if (H5Lexists(file.get(), kNames[k], H5P_DEFAULT) <= 0) {
        if (k < 3) {
          throw DataError(path + ": no dataset '" + kNames[k] + "' (expected q, qd, qdd and optionally tau, each n x N)");
        }
        if (tau == TauColumns::Required) throw DataError(path + ": no dataset 'tau' (needed to fit)");
        continue;
      }
      sets[k] = Handle(H5Dopen2(file.get(), kNames[k], H5P_DEFAULT), H5Dclose);
      if (!sets[k].valid()) throw DataError(path + ": cannot open dataset '" + kNames[k] + "'");
      const auto shape = dataset_shape(sets[k].get(), path, kNames[k]);
      if (n < 0) {
        if (shape[1] > kMaxJoints) {  // as the CSV reader (core/limits.hpp)
          throw DataError(path + ": dataset '" + kNames[k] + "' has N = " + std::to_string(shape[1]) +
                          " columns: at most N = " + std::to_string(kMaxJoints) + " joints are supported");
        }
        n = shape[0];
        dof = static_cast<int>(shape[1]);
      } else if (shape[0] != n || shape[1] != dof) {
        throw DataError(path + ": dataset '" + kNames[k] + "' is " + std::to_string(shape[0]) + " x " +
                        std::to_string(shape[1]) + ", expected " + std::to_string(n) + " x " + std::to_string(dof) +
                        " like 'q'");
      }
    }
    if (dof < 1) throw DataError(path + ": datasets with N = 0 columns (expected n x N, N >= 1)");
    if (n < 1) throw DataError(path + ": no data rows");
  });
  LocalDataset out;
  out.rows = even_partition(comm, n);
  const Index count = out.rows.count;
  out.data.dof = dof;
  std::vector<double> buffer;
  comm.run([&] {
    out.data.X.resize(count, 3 * dof);
    if (sets[3].valid()) out.data.tau.resize(count, dof);
    buffer.resize(static_cast<std::size_t>(std::max<Index>(count, 1) * dof));
  });
  const Handle dxpl = transfer(comm);
  for (std::size_t k = 0; k < kNames.size(); ++k) {
    if (!sets[k].valid()) continue;
    herr_t status = 0;
    {
      Handle space(H5Dget_space(sets[k].get()), H5Sclose);
      const Handle mem = select_rows(space.get(), out.rows.first, count, dof);
      status = H5Dread(sets[k].get(), H5T_NATIVE_DOUBLE, mem.get(), space.get(), dxpl.get(), buffer.data());
    }
    comm.run([&] {
      if (status < 0) throw IoError("cannot read '" + path + "': dataset '" + kNames[k] + "' failed to read");
      row_major_into(buffer, dof, k < 3 ? out.data.X : out.data.tau, k < 3 ? static_cast<Index>(k) * dof : 0);
    });
  }
  comm.run([&] { check_finite(out.data, out.rows, path); });
  return out;
}

void write_hdf5(const Communicator& comm, const std::string& path, const Dataset& local) {
  quiet_hdf5();
  check_same_layout(comm, local);
  const Partition rows = partition_of(comm, local.size());
  const int dof = local.dof;
  CollectiveOutput output(comm, path);
  {
    Handle file;
    {
      const Handle fapl = file_access(comm);
      file = Handle(H5Fcreate(output.temp().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);  // collective
    }
    comm.run([&] {
      if (!file.valid()) throw IoError("cannot write '" + path + "': cannot create an HDF5 file beside it");
    });
    const Handle dxpl = transfer(comm);
    const std::array<hsize_t, 2> dims = {static_cast<hsize_t>(rows.total), static_cast<hsize_t>(dof)};
    for (std::size_t k = 0; k < (local.has_tau() ? 4u : 3u); ++k) {
      std::vector<double> values;
      comm.run([&] {
        values = k < 3 ? row_major_from(local.X, static_cast<Index>(k) * dof, dof) : row_major_from(local.tau, 0, dof);
        if (values.empty()) values.resize(1);  // a valid pointer for a rank with no rows
      });
      herr_t status = -1;
      {
        Handle space(H5Screate_simple(2, dims.data(), nullptr), H5Sclose);
        Handle set(H5Dcreate2(file.get(), kNames[k], H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                              H5P_DEFAULT),
                   H5Dclose);
        if (set.valid()) {
          const Handle mem = select_rows(space.get(), rows.first, rows.count, dof);
          status = H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, mem.get(), space.get(), dxpl.get(), values.data());
        }
      }
      comm.run([&] {
        if (status < 0) throw IoError("cannot write '" + path + "': dataset '" + kNames[k] + "' failed to write");
      });
    }
    const herr_t closed = file.close();  // collective
    comm.run([&] {
      if (closed < 0) throw IoError("cannot write '" + path + "': closing the HDF5 file failed");
    });
  }
  output.commit();
}

void write_csv_collective(const Communicator& comm, const std::string& path, const std::vector<std::string>& header,
                          const MatrixCRef& local) {
  const MpiCommunicator* mpi = as_mpi(comm);
  if (mpi == nullptr) throw_invalid("communicator", "an MPI communicator", "another kind");
  const std::vector<std::int64_t> cols = comm.gather(static_cast<std::int64_t>(local.cols()));
  constexpr Index kPiece = 4096;  // rows formatted at a time
  const std::string head = dynkern::detail::csv_header_line(header);
  std::int64_t bytes = 0;
  std::string text;
  comm.run([&] {
    for (std::size_t r = 0; r < cols.size(); ++r) {
      if (cols[r] != static_cast<std::int64_t>(header.size())) {
        throw_invalid("columns of rank " + std::to_string(r), std::to_string(header.size()) + " (the header)",
                      std::to_string(cols[r]));
      }
    }
    if (comm.rank() == 0) bytes += static_cast<std::int64_t>(head.size());
    for (Index r0 = 0; r0 < local.rows(); r0 += kPiece) {  // pass 1: this rank's length
      text.clear();
      dynkern::detail::append_csv_rows(local, r0, std::min(local.rows(), r0 + kPiece), text);
      bytes += static_cast<std::int64_t>(text.size());
    }
  });
  const std::vector<std::int64_t> sizes = comm.gather(bytes);
  MPI_Offset offset = 0;
  for (int r = 0; r < comm.rank(); ++r) offset += sizes[static_cast<std::size_t>(r)];
  CollectiveOutput output(comm, path);
  MPI_File fh = MPI_FILE_NULL;
  const int opened = MPI_File_open(mpi->handle(), output.temp().c_str(), MPI_MODE_CREATE | MPI_MODE_WRONLY,
                                   MPI_INFO_NULL, &fh);
  int status = MPI_SUCCESS;
  auto write = [&](const std::string& s) {
    MPI_Status st;
    if (status == MPI_SUCCESS && !s.empty()) {
      status = MPI_File_write_at(fh, offset, s.data(), static_cast<int>(s.size()), MPI_CHAR, &st);
    }
    offset += static_cast<MPI_Offset>(s.size());
  };
  // The file is closed by every rank (a collective call) before the outcome is agreed.
  std::exception_ptr error;
  try {
    if (opened != MPI_SUCCESS) throw IoError("cannot write '" + path + "': cannot create a file beside it");
    if (comm.rank() == 0) write(head);
    for (Index r0 = 0; r0 < local.rows(); r0 += kPiece) {  // pass 2: format again and write
      text.clear();
      dynkern::detail::append_csv_rows(local, r0, std::min(local.rows(), r0 + kPiece), text);
      write(text);
    }
    if (status != MPI_SUCCESS) throw IoError("cannot write '" + path + "': write failed");
  } catch (...) {
    error = std::current_exception();
  }
  const int closed = opened == MPI_SUCCESS ? MPI_File_close(&fh) : MPI_SUCCESS;
  comm.check(error);
  comm.run([&] {
    if (closed != MPI_SUCCESS) throw IoError("cannot write '" + path + "': closing the file failed");
  });
  output.commit();
}

}  // namespace dynkern::distributed::detail
