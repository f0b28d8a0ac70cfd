#pragma once
// The transport of `FitOptions::progress` from fit_model to the engines
// (private). fit_model installs the hook for the calling thread for the
// duration of the fit (ProgressScope); the solvers and engines call
// `progress_step` at their step boundaries on that thread, outside their
// OpenMP regions. Thread-local, so that the many layers between fit_model
// and a Cholesky panel need no extra parameter, and so that fits on other
// threads see no hook. Without a hook a step costs one thread-local load.

#include "dynkern/core/progress.hpp"
#include "dynkern/core/types.hpp"

namespace dynkern::detail {

/// The hook active on this thread (null: none).
const ProgressCallback*& active_progress();

/// Installs `hook` (none when empty) for this thread until destruction, then
/// restores the previous one (also when an exception unwinds).
class ProgressScope {
 public:
  explicit ProgressScope(const ProgressCallback& hook)
      : previous_(active_progress()) {
    active_progress() = hook ? &hook : nullptr;
  }
  ~ProgressScope() { active_progress() = previous_; }
  ProgressScope(const ProgressScope&) = delete;
  ProgressScope& operator=(const ProgressScope&) = delete;

 private:
  const ProgressCallback* previous_;
};

/// Whether a hook is active on this thread (the engines then cut their
/// parallel work into steps).
inline bool progress_active() { return active_progress() != nullptr; }

/// Calls the active hook with (done, total), if any, unless inside an OpenMP
/// parallel region (where an exception must not be thrown: then nothing).
/// May throw whatever the hook throws.
void progress_step(Index done, Index total);

}  // namespace dynkern::detail
