#include "dynkern/core/resources.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "dynkern/core/error.hpp"
#include "core/numbers.hpp"

namespace dynkern {

namespace {


// "MemAvailable:   21576128 kB" lines of /proc/meminfo, in bytes; +inf when unreadable.
double meminfo_bytes() {
  std::FILE* f = std::fopen("/proc/meminfo", "r");
  if (f == nullptr) return kInf;
  char line[256];
  double available = -1.0, swap = 0.0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    unsigned long long kib = 0;
    if (std::sscanf(line, "MemAvailable: %llu kB", &kib) == 1) available = 1024.0 * static_cast<double>(kib);
    if (std::sscanf(line, "SwapFree: %llu kB", &kib) == 1) swap = 1024.0 * static_cast<double>(kib);
  }
  std::fclose(f);
  return available < 0.0 ? kInf : available + swap;
}

// RLIMIT_AS minus the current virtual size; +inf without a limit.
double address_space_left() {
  struct rlimit limit {};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return kInf;
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  unsigned long long pages = 0;
  if (f != nullptr) {
    if (std::fscanf(f, "%llu", &pages) != 1) pages = 0;
    std::fclose(f);
  }
  const double used = static_cast<double>(pages) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  return std::max(0.0, static_cast<double>(limit.rlim_cur) - used);
}

[[noreturn]] void refuse(std::string_view what, double bytes, const std::string& available) {
  throw ResourceError(std::string(what) + " needs " + format_bytes(bytes) + "; available: " + available);
}

}  // namespace

std::string MemoryBudget::describe() const {
  if (address_space < physical) return format_bytes(address_space) + " (left under the address-space limit, ulimit -v)";
  return format_bytes(physical) + " (MemAvailable + SwapFree)";
}

MemoryBudget memory_budget() { return {meminfo_bytes(), address_space_left()}; }

void require_memory(std::string_view what, double bytes) {
  const MemoryBudget budget = memory_budget();
  if (!(bytes <= budget.bytes())) refuse(what, bytes, budget.describe());
}

void require_address_space(std::string_view what, double bytes) {
  const double left = address_space_left();
  if (!(bytes <= left)) refuse(what, bytes, format_bytes(left) + " (left under the address-space limit, ulimit -v)");
}

std::string format_bytes(double bytes) {
  static const char* const units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  if (!std::isfinite(bytes)) return "unlimited";
  int u = 0;
  while (u < 4 && bytes >= 1024.0) {
    bytes /= 1024.0;
    ++u;
  }
  char buffer[48];
  if (u == 0) {
    std::snprintf(buffer, sizeof buffer, "%.0f B", bytes);
  } else {
    std::snprintf(buffer, sizeof buffer, bytes < 1e4 ? "%.1f %s" : "%.2g %s", bytes, units[u]);
  }
  return buffer;
}

}  // namespace dynkern
