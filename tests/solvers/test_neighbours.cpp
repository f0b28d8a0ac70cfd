// The fixed-radius neighbour search (k-d tree and blocked scan) against a
// brute-force scan written here, on i.i.d. and trajectory-like points, with
// duplicates, n = 1 and invalid input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "dynkern/core/threads.hpp"
#include "dynkern/solvers/neighbours.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

using testing::Lcg;

PointSet random_points(Index n, Index d, unsigned long long seed) {
  Lcg g{seed};
  PointSet p;
  p.features.resize(n, d);
  for (Index i = 0; i < n; ++i) {
    for (Index k = 0; k < d; ++k) p.features(i, k) = g.uniform(-1.0, 1.0);
  }
  return p;
}

// Points along a smooth curve with small noise: locally dense, like logged trajectories.
PointSet curve_points(Index n, Index d, unsigned long long seed) {
  Lcg g{seed};
  PointSet p;
  p.features.resize(n, d);
  for (Index i = 0; i < n; ++i) {
    const double t = 0.01 * static_cast<double>(i);
    for (Index k = 0; k < d; ++k) p.features(i, k) = std::sin((1.0 + 0.3 * k) * t + k) + 1e-3 * g.uniform(-1.0, 1.0);
  }
  return p;
}

// The reference, independent of the library: plain Euclidean distance.
std::vector<Index> naive(const PointSet& pts, const PointSet& q, Index i, double r) {
  std::vector<Index> out;
  for (Index j = 0; j < pts.size(); ++j) {
    if ((pts.features.row(j) - q.features.row(i)).norm() < r) out.push_back(j);
  }
  return out;
}

// Equal up to points whose distance is within rounding of the radius (where
// the naive norm and the library's canonical sum may legitimately disagree).
void expect_same_sets(const std::vector<Index>& got, const std::vector<Index>& ref, const PointSet& pts,
                      const PointSet& q, Index i, double r) {
  std::vector<Index> diff;
  std::set_symmetric_difference(got.begin(), got.end(), ref.begin(), ref.end(), std::back_inserter(diff));
  for (Index j : diff) {
    const double dist = (pts.features.row(j) - q.features.row(i)).norm();
    EXPECT_NEAR(dist, r, 1e-12 * (1.0 + r)) << "query " << i << " point " << j;
  }
  EXPECT_TRUE(std::is_sorted(got.begin(), got.end()));
}

TEST(Neighbours, TreeScanAndBruteForceAgreeWithNaiveScan) {
  for (const auto& [pts, radius] : {std::pair{random_points(777, 3, 1), 0.3}, std::pair{random_points(555, 21, 2), 1.9},
                                    std::pair{curve_points(1500, 7, 3), 0.05}}) {
    const RadiusNeighbours index(pts);
    ASSERT_EQ(index.size(), pts.size());
    const PointSet queries = random_points(91, pts.features.cols(), 4);
    std::vector<Index> got;
    for (Index i = 0; i < queries.size(); ++i) {
      const std::vector<Index> ref = naive(pts, queries, i, radius);
      index.find(queries, i, radius, got);
      expect_same_sets(got, ref, pts, queries, i, radius);
      EXPECT_EQ(brute_force_neighbours(pts, queries, i, radius), got);
    }
    for (NeighbourStrategy s : {NeighbourStrategy::Tree, NeighbourStrategy::Scan, NeighbourStrategy::Auto}) {
      std::vector<std::vector<Index>> lists;
      index.find_block(queries, 5, 90, radius, lists, s);
      ASSERT_EQ(lists.size(), 85u);
      for (Index i = 5; i < 90; ++i) {
        // Every strategy decides membership by the same canonical distance: identical sets.
        EXPECT_EQ(lists[static_cast<std::size_t>(i - 5)], brute_force_neighbours(pts, queries, i, radius));
      }
    }
  }
}

TEST(Neighbours, PairsAreTheUpperTriangleOfTheBruteForceSetsAtAnyThreadCount) {
  for (const auto& [pts, radius] : {std::pair{random_points(1100, 4, 5), 0.35}, std::pair{curve_points(2100, 7, 6), 0.04},
                                    std::pair{random_points(300, 21, 7), 2.2}}) {
    const RadiusNeighbours index(pts);
    std::vector<RadiusPairs> results;
    for (int threads : {1, 2}) {
      set_num_threads(threads);
      for (NeighbourStrategy s : {NeighbourStrategy::Tree, NeighbourStrategy::Scan, NeighbourStrategy::Auto}) {
        results.push_back(index.pairs(radius, s));
      }
    }
    set_num_threads(0);
    const RadiusPairs& p = results.front();
    ASSERT_EQ(p.col_ptr.size(), static_cast<std::size_t>(pts.size()) + 1);
    Index symmetric_total = 0;
    for (Index j = 0; j < pts.size(); ++j) {
      std::vector<Index> ref = naive(pts, pts, j, radius);
      symmetric_total += static_cast<Index>(ref.size());
      ref.erase(std::upper_bound(ref.begin(), ref.end(), j), ref.end());
      const std::vector<Index> got(p.row.begin() + p.col_ptr[static_cast<std::size_t>(j)],
                                   p.row.begin() + p.col_ptr[static_cast<std::size_t>(j) + 1]);
      expect_same_sets(got, ref, pts, pts, j, radius);
      ASSERT_FALSE(got.empty());
      EXPECT_EQ(got.back(), j);  // the diagonal, last
    }
    // Symmetry: 2·(upper incl. diagonal) − n = the full count.
    EXPECT_EQ(2 * static_cast<Index>(p.row.size()) - pts.size(), symmetric_total);
    for (const RadiusPairs& q : results) {
      EXPECT_EQ(q.col_ptr, p.col_ptr);
      EXPECT_EQ(q.row, p.row);
    }
  }
}

TEST(Neighbours, DuplicatesSinglePointAndEdgeCases) {
  PointSet pts = random_points(200, 5, 8);
  pts.features.bottomRows(50) = pts.features.topRows(50);  // exact duplicates: distance 0 < r
  const RadiusNeighbours index(pts);
  const RadiusPairs p = index.pairs(1e-100, NeighbourStrategy::Tree);
  const RadiusPairs q = index.pairs(1e-100, NeighbourStrategy::Scan);
  EXPECT_EQ(p.row, q.row);
  EXPECT_EQ(static_cast<Index>(p.row.size()), 200 + 50);  // the diagonal and the 50 duplicate pairs
  for (Index j = 150; j < 200; ++j) {
    ASSERT_EQ(p.col_ptr[static_cast<std::size_t>(j) + 1] - p.col_ptr[static_cast<std::size_t>(j)], 2);
    EXPECT_EQ(p.row[static_cast<std::size_t>(p.col_ptr[static_cast<std::size_t>(j)])], j - 150);
  }

  const PointSet one = random_points(1, 3, 9);
  const RadiusNeighbours single(one);
  const RadiusPairs s = single.pairs(0.5);
  EXPECT_EQ(s.col_ptr, (std::vector<std::int64_t>{0, 1}));
  EXPECT_EQ(s.row, (std::vector<std::int64_t>{0}));
  std::vector<Index> out;
  const PointSet far = random_points(1, 3, 10);
  single.find(far, 0, 1e-6, out);
  EXPECT_TRUE(out.empty());

  EXPECT_THROW(index.find(pts, 0, 0.0, out), std::invalid_argument);
  EXPECT_THROW(index.find(pts, 0, -1.0, out), std::invalid_argument);
  EXPECT_THROW(index.find(pts, 0, std::nan(""), out), std::invalid_argument);
  EXPECT_THROW(index.find(one, 0, 1.0, out), std::invalid_argument);  // width 3, index width 5
  EXPECT_THROW(index.find(pts, 200, 1.0, out), std::invalid_argument);
  PointSet bad = random_points(10, 2, 11);
  bad.features(3, 1) = std::nan("");
  EXPECT_THROW(RadiusNeighbours{bad}, std::invalid_argument);
}

TEST(Neighbours, SquaredDistanceIsSymmetricBitwise) {
  const PointSet a = random_points(40, 28, 12);
  const PointSet b = random_points(30, 28, 13);
  for (Index i = 0; i < a.size(); ++i) {
    for (Index j = 0; j < b.size(); ++j) {
      const double d = squared_distance(a, i, b, j);
      EXPECT_EQ(d, squared_distance(b, j, a, i));
      EXPECT_NEAR(d, (a.features.row(i) - b.features.row(j)).squaredNorm(), 1e-13 * (1.0 + d));
    }
  }
}

}  // namespace
}  // namespace dynkern
