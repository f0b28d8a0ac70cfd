// The low-rank solvers never hold the n × m (or n × D) block: a child process
// fits at a size where that block alone would take 1 GiB, and its peak
// resident set size (getrusage via wait4, KiB) must stay far below.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <functional>

#include "dynkern/solvers/nystrom.hpp"
#include "dynkern/solvers/random_features.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

constexpr Index kRows = Index{1} << 20;  // n
constexpr Index kRank = 128;             // m or D: n·m doubles = 1 GiB

// Runs `body` in a forked child (before this process has started any OpenMP
// team, so the child may use one) and returns its peak RSS in KiB, or -1 when
// the child failed.
long child_peak_kib(const std::function<bool()>& body) {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(body() ? 0 : 1);
  int status = 0;
  struct rusage usage {};
  ::wait4(pid, &status, 0, &usage);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
  return usage.ru_maxrss;
}

Matrix inputs() { return testing::random_inputs(kRows, 1, 3); }

TEST(LowrankMemory, NystromFitNeverStoresTheNxMBlock) {
  const long kib = child_peak_kib([] {
    const Matrix X = inputs();
    const Matrix Y = testing::smooth_targets(X, 1);
    const RbfKernel kernel(1, 2.0);
    NystromOptions o;
    o.rank = kRank;
    const NystromFit fit = fit_nystrom(kernel, kernel.prepare(X), Y, {1e-3}, o);
    return fit.status == Status::Successful && fit.alpha.rows() == kRank;
  });
  ASSERT_GT(kib, 0) << "the child's fit failed";
  std::printf("peak RSS of the child: %ld KiB\n", kib);
  // Data: X (24 MiB), Y (8 MiB), features (24 MiB); the n × m block would be 1 GiB.
  EXPECT_LT(kib, 400 * 1024) << "peak RSS " << kib << " KiB";
}

TEST(LowrankMemory, RandomFeatureFitNeverStoresZ) {
  const long kib = child_peak_kib([] {
    const Matrix X = inputs();
    const Matrix Y = testing::smooth_targets(X, 1);
    RandomFeatureOptions o;
    o.features = kRank;
    const RandomFeatureFit fit = fit_random_features(RbfsKernel(1, 2.0), X, Y, {1e-3}, o);
    return fit.status == Status::Successful && fit.weights.rows() == kRank;
  });
  ASSERT_GT(kib, 0) << "the child's fit failed";
  std::printf("peak RSS of the child: %ld KiB\n", kib);
  EXPECT_LT(kib, 400 * 1024) << "peak RSS " << kib << " KiB";
}

}  // namespace
}  // namespace dynkern
