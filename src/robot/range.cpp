#include "dynkern/robot/range.hpp"

#include <cmath>
#include <string>

#include "dynkern/core/error.hpp"

namespace dynkern {

void Range::validate(std::string_view name, bool allow_point) const {
  const std::string got = format_value(lo) + "," + format_value(hi);
  if (!std::isfinite(lo) || !std::isfinite(hi) || !std::isfinite(hi - lo)) {
    throw_invalid(name, "finite bounds lo,hi", got);
  }
  if (allow_point ? !(lo <= hi) : !(lo < hi)) {
    throw_invalid(name, allow_point ? "lo <= hi" : "lo < hi", got);
  }
}

double Range::draw(Rng& rng) const {
  const double u = rng.uniform();
  if (!(lo < hi)) return lo;
  const double r = lo + (hi - lo) * u;
  return r < hi ? r : std::nextafter(hi, lo);
}

}  // namespace dynkern
