#pragma once
/// \file
/// A closed numeric interval [lo, hi] from which the simulator draws values
/// uniformly (robot parameters, joint states).

#include <string_view>

#include "dynkern/core/random.hpp"

namespace dynkern {

/// The interval [lo, hi] (units of the quantity it bounds).
struct Range {
  double lo = 0.0;
  double hi = 0.0;

  /// Throws `InvalidArgument` naming `name` unless lo and hi are finite and
  /// lo ≤ hi (lo < hi when `allow_point` is false).
  void validate(std::string_view name, bool allow_point = true) const;
  /// A uniform draw in [lo, hi) (exactly `lo` when lo = hi); one call of
  /// `rng.uniform()` either way, so draw sequences do not depend on widths.
  double draw(Rng& rng) const;
  double width() const { return hi - lo; }
};

}  // namespace dynkern
