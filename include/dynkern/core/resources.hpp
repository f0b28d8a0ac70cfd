#pragma once
/// \file
/// How much memory the process may still allocate, checked before large
/// allocations so that a request too large ends in a `ResourceError` that
/// says what was asked for, how much it needs and what is available, instead
/// of `std::bad_alloc` or the out-of-memory killer (docs/guide.md, "Limits").

#include <string>
#include <string_view>

namespace dynkern {

/// What the process may still allocate, in bytes (+inf where unknown or unlimited).
struct MemoryBudget {
  double physical = 0.0;       ///< MemAvailable + SwapFree of /proc/meminfo
  double address_space = 0.0;  ///< RLIMIT_AS (`ulimit -v`) minus the current address space (/proc/self/statm)

  /// min(physical, address_space).
  double bytes() const { return physical < address_space ? physical : address_space; }
  /// "15.2 GiB (MemAvailable + SwapFree)" or, when the address-space limit is
  /// the smaller, "1.3 GiB (left under the address-space limit, ulimit -v)".
  std::string describe() const;
};

/// Reads the budget now (two small /proc reads; O(1)).
MemoryBudget memory_budget();

/// Throws `ResourceError` "<what> needs <bytes>; available: <budget>" when
/// `bytes` exceeds `memory_budget().bytes()`. `bytes` is a double so that
/// requests beyond 2^64 (n² of a huge n) are expressed without overflow.
void require_memory(std::string_view what, double bytes);

/// As `require_memory` against the address-space limit only: for mappings
/// that reserve address space but are touched little (thread stacks,
/// OpenBLAS's per-thread buffers).
void require_address_space(std::string_view what, double bytes);

/// "512 B", "3.5 KiB", "7.2 GiB", "6.6e+06 TiB".
std::string format_bytes(double bytes);

}  // namespace dynkern
