// Data sets spread over ranks: each rank's byte range of a CSV file, and the
// dispatch to HDF5 and to the collective writers (src/distributed/data_io.hpp).
#include "dynkern/distributed/data.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "distributed/data_io.hpp"
#include "dynkern/core/error.hpp"
#include "io/csv_lines.hpp"

namespace dynkern::distributed {

namespace {

// A regular file read with pread (a rank reads only the bytes it needs).
class InputFile {
 public:
  explicit InputFile(const std::string& path) : path_(path) { fd_ = dynkern::detail::open_regular_file(path, size_); }
  ~InputFile() { ::close(fd_); }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  std::size_t size() const { return size_; }

  // Bytes [offset, offset + length) (clipped to the file).
  std::string read(std::size_t offset, std::size_t length) const {
    length = offset >= size_ ? 0 : std::min(length, size_ - offset);
    std::string out(length, '\0');
    std::size_t done = 0;
    while (done < length) {
      const ssize_t got = ::pread(fd_, out.data() + done, length - done, static_cast<off_t>(offset + done));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) throw IoError("cannot read '" + path_ + "': " + (got < 0 ? std::strerror(errno) : "file shrank"));
      done += static_cast<std::size_t>(got);
    }
    return out;
  }

  // Offset just past the first '\n' at or after `pos`, or size() when none.
  std::size_t after_newline(std::size_t pos) const {
    constexpr std::size_t kChunk = std::size_t{1} << 16;
    for (; pos < size_; pos += kChunk) {
      const std::string chunk = read(pos, kChunk);
      const std::size_t at = chunk.find('\n');
      if (at != std::string::npos) return pos + at + 1;
    }
    return size_;
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::size_t size_ = 0;
};

// This rank's part of a CSV file: the header line and the lines that start in
// its share [b + B·r/P, b + B·(r+1)/P) of the body (b: the body's first byte,
// B: its length).
struct CsvPart {
  std::string header;
  std::string body;
  bool header_blank = false;
};

CsvPart read_csv_part(const Communicator& comm, const std::string& path) {
  const InputFile file(path);
  const std::size_t body_begin = file.after_newline(0);
  CsvPart part;
  part.header = file.read(0, body_begin);
  if (!part.header.empty() && part.header.back() == '\n') part.header.pop_back();
  part.header_blank = part.header.find_first_not_of(" \t\r\n") == std::string::npos ||
                      part.header == "\xEF\xBB\xBF";
  const std::size_t length = file.size() - body_begin;
  const auto p = static_cast<std::size_t>(comm.size());
  const auto r = static_cast<std::size_t>(comm.rank());
  // The first line starting at or after a byte offset.
  auto line_start = [&](std::size_t offset) {
    return offset <= body_begin ? body_begin : file.after_newline(offset - 1);
  };
  const std::size_t begin = line_start(body_begin + length * r / p);
  const std::size_t end = line_start(body_begin + length * (r + 1) / p);
  part.body = file.read(begin, end - begin);
  return part;
}

LocalDataset read_csv_share(const Communicator& comm, const std::string& path, TauColumns tau) {
  CsvPart part;
  dynkern::detail::CsvLineCount lines;
  comm.run([&] {
    part = read_csv_part(comm, path);
    lines = dynkern::detail::count_csv_lines(part.body);
  });
  const std::vector<std::int64_t> all_lines = comm.gather(static_cast<std::int64_t>(lines.lines));
  const std::vector<std::int64_t> nonblank = comm.gather(static_cast<std::int64_t>(lines.nonblank));
  const auto me = static_cast<std::size_t>(comm.rank());
  // Trailing blank lines of the file are ignored: a rank keeps all its lines
  // when a later rank has a non-blank one, else those up to its last non-blank.
  bool later = false;
  std::size_t first_line = 2;  // the header is line 1
  std::int64_t any_nonblank = 0;
  for (std::size_t q = 0; q < all_lines.size(); ++q) {
    if (q > me && nonblank[q] > 0) later = true;
    if (q < me) first_line += static_cast<std::size_t>(all_lines[q]);
    any_nonblank += nonblank[q];
  }
  const std::size_t rows = later ? lines.lines : lines.nonblank;
  LocalDataset out;
  comm.run([&] {
    if (part.header_blank && any_nonblank == 0) {
      throw dynkern::detail::empty_dataset_file(path);
    }
    out.data = dynkern::detail::parse_dataset_csv_lines(part.header, part.body, rows, first_line, path, tau);
  });
  out.rows = partition_of(comm, out.data.size());
  comm.run([&] {
    if (out.rows.total == 0) throw DataError(path + ": no data rows after the header");
  });
  return out;
}

}  // namespace

bool is_hdf5_path(const std::string& path) { return path.ends_with(".h5") || path.ends_with(".hdf5"); }

LocalDataset read_dataset(const Communicator& comm, const std::string& path, TauColumns tau) {
  if (is_hdf5_path(path)) return detail::read_hdf5(comm, path, tau);
  if (comm.size() > 1) return read_csv_share(comm, path, tau);
  LocalDataset out;  // one process: the whole-file reader, as without MPI
  comm.run([&] { out.data = read_dataset_csv(path, tau); });
  out.rows = Partition{&comm, 0, out.data.size(), out.data.size()};
  return out;
}

void write_dataset(const Communicator& comm, const std::string& path, const Dataset& local) {
  if (is_hdf5_path(path)) {
    detail::write_hdf5(comm, path, local);
    return;
  }
  comm.run([&] {
    if (local.X.cols() != 3 * local.dof || (local.has_tau() && local.tau.rows() != local.X.rows())) {
      throw_invalid("Dataset sizes", "X n x 3N and tau n x N", std::to_string(local.X.rows()) + " x " +
                                                                 std::to_string(local.X.cols()) + " and " +
                                                                 std::to_string(local.tau.rows()) + " x " +
                                                                 std::to_string(local.tau.cols()));
    }
  });
  const Index cols = local.X.cols() + local.tau.cols();
  Matrix all(local.X.rows(), cols);
  all.leftCols(local.X.cols()) = local.X;
  all.rightCols(local.tau.cols()) = local.tau;
  write_csv(comm, path, dataset_header(local.dof, local.has_tau()), all);
}

void write_csv(const Communicator& comm, const std::string& path, const std::vector<std::string>& header,
               const MatrixCRef& local) {
  if (comm.size() == 1) {
    comm.run([&] { dynkern::write_csv(path, header, local); });
    return;
  }
  detail::write_csv_collective(comm, path, header, local);
}

}  // namespace dynkern::distributed
