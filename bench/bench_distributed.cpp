// Distributed benchmarks (docs/distributed.md, "Measured"), one MPI program
// run under mpirun -np P by bench/run_distributed_bench.sh:
//
//   bench_distributed allreduce --doubles D --repeats R
//       MPI_Allreduce(MPI_SUM) against Communicator::sum (the rank-order sum)
//       on D doubles: median seconds, and whether MPI_Allreduce's result
//       equals the rank-order sum bit for bit and is the same on every rank.
//   bench_distributed nystrom --n N --m M --repeats R [--formulation F]
//       fit_nystrom over the ranks (rbfs, σ = 4, λ = 1e-3, uniform centres;
//       7-DOF random states generated per global row, so every P fits the
//       same data): median wall seconds of the fit, and of one pass's sum.
//   bench_distributed cholesky --n N --repeats R [--single]
//       ScaLAPACK pdpotrf of K + λI (rbfs, n × n) over the ranks, or with
//       --single (one process, no mpirun) dynkern's tiled Cholesky: median
//       seconds and GFLOP/s (n³/3 flops).
//
// Threads: OMP_NUM_THREADS (the script sets P × threads = the cores used).
// Rank 0 prints one line of key=value pairs.
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <string>
#include <vector>

#include "distributed/scalapack.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "dynkern/solvers/cholesky.hpp"
#include "dynkern/solvers/nystrom.hpp"
#include "dynkern/tiles/gram.hpp"

namespace {

using namespace dynkern;
using distributed::Communicator;
using distributed::Partition;

constexpr int kDof = 7;

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string option(int argc, char** argv, const char* name, const char* fallback) {
  for (int i = 2; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  }
  return fallback;
}

bool flag(int argc, char** argv, const char* name) {
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], name) == 0) return true;
  }
  return false;
}

// Rows [p.first, p.first + p.count) of a random 7-DOF data set: row i from
// its own stream, so the data do not depend on P.
void local_rows(const Partition& p, Matrix& X, Matrix& Y) {
  X.resize(p.count, 3 * kDof);
  Y.resize(p.count, kDof);
  for (Index i = 0; i < p.count; ++i) {
    Rng rng(2024, static_cast<std::uint64_t>(p.first + i));
    for (int j = 0; j < kDof; ++j) {
      X(i, j) = rng.uniform(-M_PI, M_PI);
      X(i, kDof + j) = rng.uniform(-2.0, 2.0);
      X(i, 2 * kDof + j) = rng.uniform(-4.0, 4.0);
    }
    for (int j = 0; j < kDof; ++j) Y(i, j) = std::sin(X(i, j)) * X(i, 2 * kDof + j) + X(i, kDof + j);
  }
}

int bench_allreduce(const Communicator& comm, int argc, char** argv) {
  const auto count = static_cast<std::size_t>(std::stoll(option(argc, argv, "--doubles", "2001000")));
  const int repeats = std::stoi(option(argc, argv, "--repeats", "5"));
  std::vector<double> mine(count);
  Rng rng(7, static_cast<std::uint64_t>(comm.rank()));
  for (double& v : mine) v = rng.uniform(-1.0, 1.0);
  std::vector<double> a(count), b(count);
  std::vector<double> t_mpi, t_ours;
  for (int r = 0; r < repeats; ++r) {
    MPI_Barrier(MPI_COMM_WORLD);
    double t = now();
    MPI_Allreduce(mine.data(), a.data(), static_cast<int>(count), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    t_mpi.push_back(now() - t);
    b = mine;
    MPI_Barrier(MPI_COMM_WORLD);
    t = now();
    comm.sum(b.data(), b.size());
    t_ours.push_back(now() - t);
  }
  // MPI's result against the rank-order sum, and across ranks (rank 0's copy).
  std::int64_t differ = 0;
  for (std::size_t i = 0; i < count; ++i) differ += a[i] != b[i] ? 1 : 0;
  std::vector<double> a0 = a;
  comm.broadcast(a0.data(), a0.size() * sizeof(double), 0);
  std::int64_t across = 0;
  for (std::size_t i = 0; i < count; ++i) across += a0[i] != a[i] ? 1 : 0;
  comm.sum(&differ, 1);
  comm.sum(&across, 1);
  if (comm.rank() == 0) {
    std::printf("allreduce P=%d doubles=%zu mpi_allreduce_s=%.6f rank_order_sum_s=%.6f "
                "mpi_vs_rank_order_differing=%lld mpi_ranks_differing=%lld\n",
                comm.size(), count, median(t_mpi), median(t_ours), static_cast<long long>(differ),
                static_cast<long long>(across));
  }
  return 0;
}

int bench_nystrom(const Communicator& comm, int argc, char** argv) {
  const Index n = std::stoll(option(argc, argv, "--n", "1000000"));
  const Index m = std::stoll(option(argc, argv, "--m", "2000"));
  const int repeats = std::stoi(option(argc, argv, "--repeats", "3"));
  const Partition part = distributed::even_partition(comm, n);
  Matrix X, Y;
  local_rows(part, X, Y);
  const Kernel kernel = RbfsKernel(kDof, 4.0);
  const PointSet points = kernel.prepare(X);
  NystromOptions opt;
  opt.rank = m;
  opt.formulation = parse_nystrom_formulation(option(argc, argv, "--formulation", "whitened"));
  std::vector<double> fits, sums;
  NystromFit fit;
  for (int r = 0; r < repeats; ++r) {
    comm.barrier();
    const double t = now();
    fit = fit_nystrom(part, kernel, points, Y, {1e-3}, opt);
    comm.barrier();
    fits.push_back(now() - t);
  }
  // One pass's reduction on its own: BᵀB's lower triangle, BᵀY, yᵀy, count.
  std::vector<double> parts(static_cast<std::size_t>(m * (m + 1) / 2 + m * kDof + kDof + 1), 1.0);
  for (int r = 0; r < repeats; ++r) {
    comm.barrier();
    const double t = now();
    comm.sum(parts.data(), parts.size());
    sums.push_back(now() - t);
  }
  if (comm.rank() == 0) {
    std::printf("nystrom P=%d threads=%d n=%lld m=%lld formulation=%s status=%s fit_s=%.3f pass_sum_s=%.4f "
                "pass_sum_bytes=%zu\n",
                comm.size(), num_threads(), static_cast<long long>(n), static_cast<long long>(m),
                to_string(fit.formulation), to_string(fit.status), median(fits), median(sums),
                parts.size() * sizeof(double));
  }
  return fit.status == Status::Successful ? 0 : 1;
}

int bench_cholesky(const Communicator& comm, int argc, char** argv) {
  const Index n = std::stoll(option(argc, argv, "--n", "20000"));
  const int repeats = std::stoi(option(argc, argv, "--repeats", "1"));
  const double flops = static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(n) / 3.0;
  const Kernel kernel = RbfsKernel(kDof, 4.0);
  std::vector<double> factor, gram;
  if (flag(argc, argv, "--single")) {
    Matrix X, Y;
    local_rows(Partition::local(n), X, Y);
    const PointSet points = kernel.prepare(X);
    Matrix a(n, n);
    for (int r = 0; r < repeats; ++r) {
      double t = now();
      gram_symmetric_into(kernel, points, a, false);
      a.diagonal().array() += 1e-2;
      gram.push_back(now() - t);
      t = now();
      const CholeskyInfo info = cholesky_in_place(a, CholeskyBackend::Tiled);
      factor.push_back(now() - t);
      if (!info.ok()) return 1;
    }
    std::printf("cholesky backend=tiled P=1 n=%lld gram_s=%.3f factor_s=%.3f gflops=%.1f\n", static_cast<long long>(n),
                median(gram), median(factor), flops / median(factor) / 1e9);
    return 0;
  }
  const Partition part = distributed::even_partition(comm, n);
  Matrix X, Y;
  local_rows(part, X, Y);
  const PointSet points = kernel.prepare(X);
  for (int r = 0; r < repeats; ++r) {
    distributed::detail::ScalapackTimes times;
    comm.barrier();
    const ExactFit fit = distributed::detail::fit_exact_scalapack(part, kernel, points, Y.leftCols(1), {1e-2}, {}, &times);
    if (fit.status != Status::Successful) return 1;
    double t[2] = {times.gram, times.factor};
    comm.max(t, 2);
    gram.push_back(t[0]);
    factor.push_back(t[1]);
  }
  if (comm.rank() == 0) {
    std::printf("cholesky backend=scalapack P=%d n=%lld gram_s=%.3f factor_s=%.3f gflops=%.1f\n", comm.size(),
                static_cast<long long>(n), median(gram), median(factor), flops / median(factor) / 1e9);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  distributed::Session session(&argc, &argv);
  const Communicator& comm = distributed::world();
  const std::string what = argc > 1 ? argv[1] : "";
  try {
    if (what == "allreduce" && session.active()) return bench_allreduce(comm, argc, argv);
    if (what == "nystrom") return bench_nystrom(comm, argc, argv);
    if (what == "cholesky") return bench_cholesky(comm, argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_distributed %s: error: %s\n", what.c_str(), e.what());
    distributed::abort_all(1);
  }
  std::fprintf(stderr, "usage: mpirun -np P bench_distributed allreduce|nystrom|cholesky [options]\n");
  return 2;
}
