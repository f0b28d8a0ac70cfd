// MPI_COMM_WORLD behind the Communicator interface, the session that
// initialises MPI, and the error agreement (builds with DYNKERN_MPI).
#include "distributed/mpi_communicator.hpp"

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <memory>
#include <string>

#include "distributed/agreement.hpp"
#include "dynkern/core/error.hpp"

namespace dynkern::distributed {

namespace detail {

namespace {

// Longest piece of a deterministic sum (doubles): bounds the receive buffer
// (one piece) and keeps MPI's int counts far from overflow.
constexpr std::size_t kSumPiece = std::size_t{1} << 22;
// Arrays with count·P up to this many doubles are summed by one allgather
// (latency-bound sizes: one collective instead of two).
constexpr std::size_t kGatherSum = std::size_t{1} << 15;
// Largest broadcast piece in bytes.
constexpr std::size_t kBroadcastPiece = std::size_t{1} << 30;

int as_int(std::size_t count, const char* what) {
  if (count > static_cast<std::size_t>(INT_MAX)) {
    throw_invalid(what, "at most 2^31 - 1 elements per call", std::to_string(count));
  }
  return static_cast<int>(count);
}

// out[i] = (((in_0[i] + in_1[i]) + in_2[i]) + …) over `parts` consecutive
// arrays of `count` values: the one summation order of every path.
void sum_in_rank_order(const double* in, std::size_t parts, std::size_t count, double* out) {
  for (std::size_t i = 0; i < count; ++i) {
    double acc = in[i];
    for (std::size_t r = 1; r < parts; ++r) acc += in[r * count + i];
    out[i] = acc;
  }
}

}  // namespace

MpiCommunicator::MpiCommunicator(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

void MpiCommunicator::sum(double* values, std::size_t count) const {
  if (size_ == 1 || count == 0) return;
  const auto parts = static_cast<std::size_t>(size_);
  if (count * parts <= kGatherSum) {
    std::vector<double> all(count * parts);
    const int n = as_int(count, "sum");
    MPI_Allgather(values, n, MPI_DOUBLE, all.data(), n, MPI_DOUBLE, comm_);
    sum_in_rank_order(all.data(), parts, count, values);
    return;
  }
  // Reduce-scatter (rank r sums segment r of every rank's piece, in rank
  // order) and allgather of the summed segments.
  std::vector<int> counts(parts), displs(parts), recv_counts(parts), recv_displs(parts);
  std::vector<double> recv, mine;
  for (std::size_t off = 0; off < count; off += kSumPiece) {
    const std::size_t len = std::min(kSumPiece, count - off);
    for (std::size_t r = 0; r < parts; ++r) {
      const std::size_t b = len * r / parts;
      const std::size_t e = len * (r + 1) / parts;
      displs[r] = static_cast<int>(b);
      counts[r] = static_cast<int>(e - b);
    }
    const auto me = static_cast<std::size_t>(rank_);
    const auto seg = static_cast<std::size_t>(counts[me]);
    for (std::size_t r = 0; r < parts; ++r) {
      recv_counts[r] = counts[me];
      recv_displs[r] = static_cast<int>(r * seg);
    }
    recv.resize(parts * seg);
    mine.resize(seg);
    MPI_Alltoallv(values + off, counts.data(), displs.data(), MPI_DOUBLE, recv.data(), recv_counts.data(),
                  recv_displs.data(), MPI_DOUBLE, comm_);
    sum_in_rank_order(recv.data(), parts, seg, mine.data());
    MPI_Allgatherv(mine.data(), counts[me], MPI_DOUBLE, values + off, counts.data(), displs.data(), MPI_DOUBLE,
                   comm_);
  }
}

void MpiCommunicator::sum(std::int64_t* values, std::size_t count) const {
  if (size_ == 1 || count == 0) return;
  MPI_Allreduce(MPI_IN_PLACE, values, as_int(count, "sum"), MPI_INT64_T, MPI_SUM, comm_);
}

void MpiCommunicator::max(double* values, std::size_t count) const {
  if (size_ == 1 || count == 0) return;
  // MPI_MAX's result does not depend on the order (NaN aside, which every
  // caller treats as failure on every rank alike).
  MPI_Allreduce(MPI_IN_PLACE, values, as_int(count, "max"), MPI_DOUBLE, MPI_MAX, comm_);
}

void MpiCommunicator::broadcast(void* data, std::size_t bytes, int root) const {
  if (root < 0 || root >= size_) {
    throw_invalid("broadcast root", "in [0, " + std::to_string(size_) + ")", std::to_string(root));
  }
  if (size_ == 1) return;
  auto* p = static_cast<char*>(data);
  for (std::size_t off = 0; off < bytes; off += kBroadcastPiece) {
    const std::size_t len = std::min(kBroadcastPiece, bytes - off);
    MPI_Bcast(p + off, static_cast<int>(len), MPI_BYTE, root, comm_);
  }
}

namespace {

// The layout of an Allgatherv: every rank's count, its offset, the total.
struct GatherLayout {
  std::vector<int> counts, offsets;
  std::size_t total = 0;
};

GatherLayout gather_layout(const std::vector<std::int64_t>& sizes) {
  GatherLayout g;
  for (const std::int64_t size : sizes) {
    g.counts.push_back(as_int(static_cast<std::size_t>(size), "gather"));
    g.offsets.push_back(as_int(g.total, "gather"));
    g.total += static_cast<std::size_t>(size);
  }
  return g;
}

}  // namespace

std::vector<double> MpiCommunicator::gather(const double* values, std::size_t count,
                                            std::vector<std::size_t>* counts) const {
  const std::vector<std::int64_t> sizes = gather(static_cast<std::int64_t>(count));
  const GatherLayout g = gather_layout(sizes);
  std::vector<double> all(g.total);
  MPI_Allgatherv(values, static_cast<int>(count), MPI_DOUBLE, all.data(), g.counts.data(), g.offsets.data(), MPI_DOUBLE,
                 comm_);
  if (counts != nullptr) counts->assign(sizes.begin(), sizes.end());
  return all;
}

std::vector<std::int64_t> MpiCommunicator::gather(std::int64_t value) const {
  std::vector<std::int64_t> all(static_cast<std::size_t>(size_));
  MPI_Allgather(&value, 1, MPI_INT64_T, all.data(), 1, MPI_INT64_T, comm_);
  return all;
}

std::vector<std::string> MpiCommunicator::gather(const std::string& text) const {
  const GatherLayout g = gather_layout(gather(static_cast<std::int64_t>(text.size())));
  std::string all(g.total, '\0');
  MPI_Allgatherv(text.data(), static_cast<int>(text.size()), MPI_CHAR, all.data(), g.counts.data(), g.offsets.data(),
                 MPI_CHAR, comm_);
  std::vector<std::string> out;
  for (std::size_t r = 0; r < g.counts.size(); ++r) {
    out.push_back(all.substr(static_cast<std::size_t>(g.offsets[r]), static_cast<std::size_t>(g.counts[r])));
  }
  return out;
}

void MpiCommunicator::barrier() const { MPI_Barrier(comm_); }

void MpiCommunicator::check(std::exception_ptr error) const {
  const int mine = error ? rank_ : size_;
  int first = size_;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm_);
  if (first == size_) return;
  if (size_ == 1) std::rethrow_exception(error);
  ErrorKind kind = ErrorKind::Runtime;
  std::string message;
  if (rank_ == first) describe(error, kind, message);
  long long header[2] = {static_cast<long long>(kind), static_cast<long long>(message.size())};
  MPI_Bcast(header, 2, MPI_LONG_LONG, first, comm_);
  message.resize(static_cast<std::size_t>(header[1]));
  MPI_Bcast(message.data(), static_cast<int>(header[1]), MPI_CHAR, first, comm_);
  throw_agreed(static_cast<ErrorKind>(header[0]), message, first);
}

const MpiCommunicator* as_mpi(const Communicator& comm) { return dynamic_cast<const MpiCommunicator*>(&comm); }

}  // namespace detail

namespace {
std::unique_ptr<detail::MpiCommunicator> g_world;  // while a session is active
}  // namespace

bool available() { return true; }

const Communicator& world() {
  if (g_world) return *g_world;
  return self();
}

Session::Session(int* argc, char*** argv) {
  if (!launched() || g_world) return;
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (initialised != 0) return;  // someone else owns MPI
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  g_world = std::make_unique<detail::MpiCommunicator>(MPI_COMM_WORLD);
  active_ = true;
}

Session::~Session() {
  if (!active_) return;
  g_world.reset();
  MPI_Finalize();
}

void abort_all(int code) {
  int initialised = 0;
  int finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  if (initialised != 0 && finalised == 0) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

}  // namespace dynkern::distributed
