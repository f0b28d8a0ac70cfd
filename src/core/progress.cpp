#include "core/progress.hpp"

#include <omp.h>

#include <algorithm>
#include <limits>

namespace dynkern::detail {

const ProgressCallback*& active_progress() {
  thread_local const ProgressCallback* hook = nullptr;
  return hook;
}

void progress_step(Index done, Index total) {
  const ProgressCallback* hook = active_progress();
  if (hook == nullptr || omp_in_parallel() != 0) return;
  constexpr Index kMax = std::numeric_limits<int>::max();
  (*hook)(static_cast<int>(std::min(done, kMax)), static_cast<int>(std::min(total, kMax)));
}

}  // namespace dynkern::detail
