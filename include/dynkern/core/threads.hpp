#pragma once
/// \file
/// Thread control for dynkern's OpenMP regions and the BLAS it calls.

namespace dynkern {

/// Sets the number of threads used by dynkern's parallel regions and by
/// OpenBLAS. `threads <= 0` restores the default (all available cores).
/// Results do not depend on this number: every parallel computation in
/// dynkern is partitioned independently of the thread count.
void set_num_threads(int threads);

/// The number of threads parallel regions will use.
int num_threads();

}  // namespace dynkern
