// The single-process communicator, partitions and the error agreement's
// exception types: every build (MPI or not).
#include "dynkern/distributed/communicator.hpp"

#include <algorithm>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>

#include "distributed/agreement.hpp"
#include "dynkern/core/error.hpp"

namespace dynkern::distributed {

namespace {

class SelfCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void sum(double*, std::size_t) const override {}
  void sum(std::int64_t*, std::size_t) const override {}
  void max(double*, std::size_t) const override {}
  void broadcast(void*, std::size_t, int root) const override {
    if (root != 0) throw_invalid("broadcast root", "0 (one process)", std::to_string(root));
  }
  std::vector<double> gather(const double* values, std::size_t count, std::vector<std::size_t>* counts) const override {
    if (counts != nullptr) counts->assign(1, count);
    return std::vector<double>(values, values + count);
  }
  std::vector<std::int64_t> gather(std::int64_t value) const override { return {value}; }
  std::vector<std::string> gather(const std::string& text) const override { return {text}; }
  void barrier() const override {}
  void check(std::exception_ptr error) const override {
    if (error) std::rethrow_exception(error);
  }
};

// The agreed form of an exception kind E.
template <class E>
class Agreed final : public E, public AgreedError {
 public:
  Agreed(const std::string& message, int origin) : E(message), AgreedError(origin) {}
};

}  // namespace

bool launched() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr ||
         std::getenv("PMI_SIZE") != nullptr;
}

const Communicator& self() {
  static const SelfCommunicator instance;
  return instance;
}

namespace detail {

void describe(const std::exception_ptr& error, ErrorKind& kind, std::string& message) {
  try {
    std::rethrow_exception(error);
  } catch (const DataError& e) {
    kind = ErrorKind::Data;
    message = e.what();
  } catch (const InvalidArgument& e) {
    kind = ErrorKind::Invalid;
    message = e.what();
  } catch (const IoError& e) {
    kind = ErrorKind::Io;
    message = e.what();
  } catch (const std::invalid_argument& e) {
    kind = ErrorKind::StdInvalid;
    message = e.what();
  } catch (const std::bad_alloc&) {
    kind = ErrorKind::Runtime;
    message = "out of memory";
  } catch (const std::exception& e) {
    kind = ErrorKind::Runtime;
    message = e.what();
  } catch (...) {
    kind = ErrorKind::Runtime;
    message = "unknown error";
  }
  std::replace(message.begin(), message.end(), '\n', ' ');  // one line
}

void throw_agreed(ErrorKind kind, const std::string& message, int origin) {
  switch (kind) {
    case ErrorKind::Data: throw Agreed<DataError>(message, origin);
    case ErrorKind::Invalid: throw Agreed<InvalidArgument>(message, origin);
    case ErrorKind::Io: throw Agreed<IoError>(message, origin);
    case ErrorKind::StdInvalid: throw Agreed<std::invalid_argument>(message, origin);
    case ErrorKind::Runtime: break;
  }
  throw Agreed<std::runtime_error>(message, origin);
}

}  // namespace detail

Partition Partition::local(Index rows) {
  if (rows < 0) throw_invalid("rows", ">= 0", std::to_string(rows));
  return Partition{&self(), 0, rows, rows};
}

void Partition::validate() const {
  if (comm == nullptr) throw_invalid("partition communicator", "not null", "null");
  const std::vector<std::int64_t> firsts = comm->gather(static_cast<std::int64_t>(first));
  const std::vector<std::int64_t> counts = comm->gather(static_cast<std::int64_t>(count));
  const std::vector<std::int64_t> totals = comm->gather(static_cast<std::int64_t>(total));
  comm->run([&] {
    std::int64_t next = 0;
    for (std::size_t r = 0; r < firsts.size(); ++r) {
      if (counts[r] < 0 || firsts[r] != next || totals[r] != totals[0]) {
        throw_invalid("partition of rank " + std::to_string(r),
                      "rows [" + std::to_string(next) + ", ...) of " + std::to_string(totals[0]) +
                          " (consecutive ranges in rank order)",
                      "[" + std::to_string(firsts[r]) + ", " + std::to_string(firsts[r] + counts[r]) + ") of " +
                          std::to_string(totals[r]));
      }
      next += counts[r];
    }
    if (next != totals[0]) {
      throw_invalid("partition total", std::to_string(next) + " (the ranks' rows)", std::to_string(totals[0]));
    }
  });
}

Partition even_partition(const Communicator& comm, Index total) {
  if (total < 0) throw_invalid("rows", ">= 0", std::to_string(total));
  const auto p = static_cast<Index>(comm.size());
  const auto r = static_cast<Index>(comm.rank());
  // ⌊r·total/P⌋ without overflow for any total < 2^63 / P.
  const auto bound = [&](Index q) { return (total / p) * q + (total % p) * q / p; };
  return Partition{&comm, bound(r), bound(r + 1) - bound(r), total};
}

Partition partition_of(const Communicator& comm, Index count) {
  if (count < 0) throw_invalid("rows", ">= 0", std::to_string(count));
  const std::vector<std::int64_t> counts = comm.gather(static_cast<std::int64_t>(count));
  Partition p{&comm, 0, count, 0};
  for (std::size_t r = 0; r < counts.size(); ++r) {
    if (static_cast<int>(r) < comm.rank()) p.first += counts[r];
    p.total += counts[r];
  }
  return p;
}

Matrix gather_rows(const Partition& rows, const MatrixCRef& local, const std::vector<Index>& global_rows) {
  const Communicator& comm = *rows.comm;
  const Index cols = local.cols();
  const auto wanted = static_cast<Index>(global_rows.size());
  std::vector<double> mine;  // records (position, row values) of the rows this rank holds
  comm.run([&] {
    if (local.rows() != rows.count) {
      throw_invalid("local rows", std::to_string(rows.count) + " (the partition's count)", std::to_string(local.rows()));
    }
    for (Index g : global_rows) {
      if (g < 0 || g >= rows.total) {
        throw_invalid("row index", "in [0, " + std::to_string(rows.total) + ")", std::to_string(g));
      }
    }
    for (Index p = 0; p < wanted && comm.size() > 1; ++p) {
      const Index g = global_rows[static_cast<std::size_t>(p)];
      if (!rows.owns(g)) continue;
      mine.push_back(static_cast<double>(p));
      for (Index c = 0; c < cols; ++c) mine.push_back(local(g - rows.first, c));
    }
  });
  if (comm.size() == 1) {  // every row is local
    Matrix out(wanted, cols);
    for (Index p = 0; p < wanted; ++p) out.row(p) = local.row(global_rows[static_cast<std::size_t>(p)] - rows.first);
    return out;
  }
  const std::vector<double> all = comm.gather(mine.data(), mine.size());
  Matrix out(wanted, cols);
  const auto record = static_cast<std::size_t>(cols + 1);
  for (std::size_t at = 0; at + record <= all.size(); at += record) {
    const auto p = static_cast<Index>(all[at]);
    for (Index c = 0; c < cols; ++c) out(p, c) = all[at + 1 + static_cast<std::size_t>(c)];
  }
  return out;
}

}  // namespace dynkern::distributed
