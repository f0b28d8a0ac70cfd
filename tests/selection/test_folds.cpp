#include <gtest/gtest.h>

#include <algorithm>

#include "dynkern/core/error.hpp"
#include "dynkern/selection/folds.hpp"

namespace dynkern {
namespace {

TEST(Folds, PartitionTheSamplesInBalancedFolds) {
  for (Index n : {3, 10, 101, 1000}) {
    for (int k : {2, 3, 5}) {
      if (k > n) continue;
      const std::vector<int> a = kfold_assignment(n, k, 42);
      ASSERT_EQ(static_cast<Index>(a.size()), n);
      std::vector<Index> sizes(static_cast<std::size_t>(k), 0);
      for (int f : a) {
        ASSERT_GE(f, 0);
        ASSERT_LT(f, k);
        ++sizes[static_cast<std::size_t>(f)];
      }
      const auto [lo, hi] = std::minmax_element(sizes.begin(), sizes.end());
      EXPECT_LE(*hi - *lo, 1);
      // fold_indices: each sample is in exactly one fold's validation set and in the other folds' training sets.
      std::vector<int> seen(static_cast<std::size_t>(n), 0);
      for (int f = 0; f < k; ++f) {
        const auto in = fold_indices(a, f, true);
        const auto out = fold_indices(a, f, false);
        EXPECT_EQ(static_cast<Index>(in.size() + out.size()), n);
        EXPECT_TRUE(std::is_sorted(in.begin(), in.end()));
        for (Index i : in) ++seen[static_cast<std::size_t>(i)];
      }
      EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
    }
  }
}

TEST(Folds, DependOnlyOnTheSeed) {
  EXPECT_EQ(kfold_assignment(500, 3, 7), kfold_assignment(500, 3, 7));
  EXPECT_NE(kfold_assignment(500, 3, 7), kfold_assignment(500, 3, 8));
  // Not the trivial round-robin of the original order.
  const auto a = kfold_assignment(500, 3, 7);
  int round_robin = 0;
  for (int i = 0; i < 500; ++i) round_robin += a[static_cast<std::size_t>(i)] == i % 3;
  EXPECT_LT(round_robin, 250);
}

TEST(Folds, RejectBadCounts) {
  EXPECT_THROW(kfold_assignment(10, 1, 0), InvalidArgument);
  EXPECT_THROW(kfold_assignment(10, 11, 0), InvalidArgument);
  EXPECT_THROW(kfold_assignment(0, 2, 0), InvalidArgument);
}

}  // namespace
}  // namespace dynkern
