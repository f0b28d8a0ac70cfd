#pragma once
// The engine's serial threshold (private; its own header so that tests can
// size problems above it without OpenMP).

namespace dynkern::engine {

/// Calls with fewer kernel entries than this (~0.3–0.6 ms of serial work) run
/// on the calling thread. Waking an idle OpenMP team costs a few µs, but on
/// an oversubscribed machine a fork-join waits for the other thread to be
/// scheduled, which cost up to 12 ms for a 0.15 ms Gram matrix here
/// (BM_Kernels_GramSmall; docs/performance.md). Above this the work amortises it.
inline constexpr double kParallelMinEntries = 262144.0;

}  // namespace dynkern::engine
