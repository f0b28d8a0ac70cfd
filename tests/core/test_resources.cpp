// Memory budget and thread start-up checks (the CLI's ulimit cases are in
// tests/cli/test_hostile_cli.cpp): a request beyond the budget is a
// ResourceError naming what, how much and what is available; thread counts
// outside [0, kMaxThreads] are invalid.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"
#include "dynkern/core/resources.hpp"
#include "dynkern/core/threads.hpp"

namespace dynkern {
namespace {

TEST(Resources, FormatBytes) {
  EXPECT_EQ(format_bytes(512), "512 B");
  EXPECT_EQ(format_bytes(1536), "1.5 KiB");
  EXPECT_EQ(format_bytes(7.5 * 1024 * 1024 * 1024), "7.5 GiB");
  EXPECT_EQ(format_bytes(std::ldexp(1.0, 60)), "1e+06 TiB");
}

TEST(Resources, BudgetIsPositiveAndRequestsBeyondItAreRefused) {
  const MemoryBudget b = memory_budget();
  EXPECT_GT(b.bytes(), 0.0);
  EXPECT_NO_THROW(require_memory("a small buffer", 1024.0));
  try {
    require_memory("the impossible buffer", 1e30);
    FAIL() << "no ResourceError";
  } catch (const ResourceError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("the impossible buffer needs ", 0), 0u) << what;
    EXPECT_NE(what.find("available: "), std::string::npos) << what;
  }
}

TEST(Resources, AddressSpaceLimitIsRead) {
  struct rlimit old {};
  ASSERT_EQ(getrlimit(RLIMIT_AS, &old), 0);
  if (old.rlim_cur != RLIM_INFINITY) GTEST_SKIP() << "already limited";
  // Lowering the soft limit is allowed; it is restored below.
  struct rlimit low = old;
  low.rlim_cur = 64ull << 40;  // 64 TiB: far above use, far below 2^64
  ASSERT_EQ(setrlimit(RLIMIT_AS, &low), 0);
  const MemoryBudget b = memory_budget();
  setrlimit(RLIMIT_AS, &old);
  EXPECT_LT(b.address_space, std::ldexp(1.0, 46));
  EXPECT_GT(b.address_space, std::ldexp(1.0, 45));
}

TEST(Threads, StartThreadsChecksTheCountAndStartsThem) {
  EXPECT_THROW(start_threads(-1), InvalidArgument);
  EXPECT_THROW(start_threads(kMaxThreads + 1), InvalidArgument);
  start_threads(3);
  EXPECT_EQ(num_threads(), 3);
  start_threads(0);
  set_num_threads(0);
}

}  // namespace
}  // namespace dynkern
