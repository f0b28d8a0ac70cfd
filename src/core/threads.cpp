#include "dynkern/core/threads.hpp"

#include <omp.h>

// OpenBLAS's own thread control (declared here so that no OpenBLAS header
// reaches the public API).
extern "C" void openblas_set_num_threads(int);

namespace dynkern {

namespace {
int default_threads() {
  static const int threads = omp_get_num_procs();
  return threads;
}
}  // namespace

void set_num_threads(int threads) {
  const int t = threads > 0 ? threads : default_threads();
  omp_set_num_threads(t);
  openblas_set_num_threads(t);
}

int num_threads() { return omp_get_max_threads(); }

}  // namespace dynkern
