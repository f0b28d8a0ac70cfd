#pragma once
/// \file
/// Thread control for dynkern's OpenMP regions and the BLAS it calls.

namespace dynkern {

/// Sets the number of threads used by dynkern's parallel regions (and by
/// OpenBLAS inside the `lapack` Cholesky backend, the one place dynkern runs
/// OpenBLAS multi-threaded). `threads <= 0` restores the default (all
/// available cores). Results do not depend on this number: every parallel
/// computation in dynkern is partitioned independently of the thread count
/// (the `lapack` backend excepted: docs/design.md, "Determinism").
void set_num_threads(int threads);

/// As `set_num_threads`, then starts the OpenMP worker threads at once, so
/// that a thread count the system cannot provide is an error here and not a
/// fatal one in the middle of the work (libgomp prints "Thread creation
/// failed" and exits). The threads are first tried out with plain pthreads
/// (same stack size as OpenMP's: OMP_STACKSIZE, else the default). Throws
/// `InvalidArgument` unless 0 <= threads <= kMaxThreads (1024), and
/// `ResourceError` naming the count, the stack each thread reserves and the
/// address space left when they cannot all be created. O(threads) thread
/// creations.
void start_threads(int threads);

/// The number of threads parallel regions will use.
int num_threads();

}  // namespace dynkern
