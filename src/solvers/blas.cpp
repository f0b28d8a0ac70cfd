#include "solvers/blas.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/resources.hpp"

namespace dynkern::blas {

namespace {
// Threads whose work buffer OpenBLAS has mapped already (the largest count
// a scope ran with): only more threads than that need new address space.
std::atomic<int> mapped_buffers{0};
}  // namespace

BlasThreads::BlasThreads(int threads) : previous_(openblas_get_num_threads()), threads_(std::max(threads, 1)) {
  const int mapped = mapped_buffers.load();
  if (threads_ > mapped) {
    // Per thread: the work buffer, a stack and OpenBLAS's smaller allocations.
    const double per_thread = kOpenBlasBufferBytes + 16.0 * 1024.0 * 1024.0;
    const MemoryBudget budget = memory_budget();
    if (mapped == 0 && budget.address_space < per_thread) {
      throw ResourceError("OpenBLAS (called by the lapack Cholesky backend and the sparse + low-rank solver) needs " +
                          format_bytes(per_thread) + " of address space for its work buffer; available: " +
                          budget.describe() + "; raise ulimit -v");
    }
    // New threads use at most half of what is left: the work needs the rest.
    const double room = std::floor(0.5 * budget.address_space / per_thread);
    threads_ = static_cast<int>(std::clamp<double>(mapped + room, 1.0, threads_));
    mapped_buffers.store(std::max(mapped, threads_));
  }
  if (threads_ != previous_) openblas_set_num_threads(threads_);
}

BlasThreads::~BlasThreads() {
  if (threads_ != previous_) openblas_set_num_threads(previous_);
}

}  // namespace dynkern::blas
