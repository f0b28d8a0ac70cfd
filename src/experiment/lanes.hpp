#pragma once
// The experiment's lanes runner: the variants of a robot side by side, one
// thread each, on a machine with no more threads than variants.

#include <atomic>
#include <cstddef>
#include <functional>

#include "dynkern/experiment/experiment.hpp"

namespace dynkern::experiment_detail {

/// How many variants run side by side: the thread count (`num_threads`) when
/// there are several variants and no more threads than variants, else 1.
int lane_count(const ExperimentConfig& config);

/// Set when a lane has thrown: the other lanes stop before their next unit.
using StopFlag = std::atomic<bool>;

/// Runs `lane(i, stop)` for i = 0 … count − 1. With `lanes` ≤ 1, in turn on
/// the calling thread (an exception propagates at once). Else one OpenMP
/// thread per lane, each of which sees a team of one in the library's
/// parallel regions; a lane that throws sets `stop`, the others are waited
/// for, and the exception of the lowest-numbered failing lane is rethrown.
void run_lanes(std::size_t count, int lanes, const std::function<void(std::size_t i, const StopFlag& stop)>& lane);

}  // namespace dynkern::experiment_detail
