#pragma once
// Numeric constants shared by the library's sources (private).
#include <limits>

namespace dynkern {

/// +∞ as a double: the "no value yet" of minima, the bound of an open range.
inline constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace dynkern
