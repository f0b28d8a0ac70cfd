#pragma once
// Shared benchmark data: n i.i.d. states of an N-joint robot in the SPEC §4
// ranges (q ∈ [−π, π], q̇ ∈ [−2, 2], q̈ ∈ [−4, 4]), from dynkern's own RNG so
// that the data are the same on every platform.
#include <cmath>
#include <cstdint>

#include "dynkern/core/random.hpp"
#include "dynkern/core/types.hpp"

namespace dynkern::bench {

/// n × 3N states (columns q, q̇, q̈), drawn row by row from `Rng(seed)`.
inline Matrix random_states(Index n, int dof, std::uint64_t seed) {
  Rng rng(seed);
  Matrix X(n, 3 * dof);
  for (Index i = 0; i < n; ++i) {
    for (int j = 0; j < dof; ++j) {
      X(i, j) = rng.uniform(-M_PI, M_PI);
      X(i, dof + j) = rng.uniform(-2.0, 2.0);
      X(i, 2 * dof + j) = rng.uniform(-4.0, 4.0);
    }
  }
  return X;
}

}  // namespace dynkern::bench
