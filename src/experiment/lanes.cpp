#include "experiment/lanes.hpp"

#include <omp.h>

#include <exception>
#include <vector>

#include "dynkern/core/threads.hpp"

namespace dynkern::experiment_detail {

int lane_count(const ExperimentConfig& config) {
  const int variants = static_cast<int>(config.variants.size());
  const int threads = num_threads();
  return variants > 1 && threads > 1 && threads <= variants ? threads : 1;
}

// With no more threads than variants (a small machine), the variants run side
// by side, one thread each: the per-fold factorizations and CG products at
// n <= 3333 use two cores at 70-95 % (docs/performance.md), two
// single-threaded searches at ~100 %. The numbers are the same either way
// (every computation is bitwise independent of the thread count); the
// fit_seconds and predict_us_per_sample columns are then single-thread times.
void run_lanes(std::size_t count, int lanes, const std::function<void(std::size_t, const StopFlag&)>& lane) {
  StopFlag stop{false};
  if (lanes <= 1) {
    for (std::size_t i = 0; i < count; ++i) lane(i, stop);
    return;
  }
  std::vector<std::exception_ptr> errors(count);
#pragma omp parallel for num_threads(lanes) schedule(static, 1)
  for (std::size_t i = 0; i < count; ++i) {
    // One thread per lane, whatever OMP_MAX_ACTIVE_LEVELS allows: the
    // library's regions inside see a team of one (a per-task setting).
    omp_set_num_threads(1);
    try {
      lane(i, stop);
    } catch (...) {
      errors[i] = std::current_exception();
      stop = true;
    }
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace dynkern::experiment_detail
