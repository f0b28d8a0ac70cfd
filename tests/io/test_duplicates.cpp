// rows_found_in / select_rows against a naive all-pairs comparison.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/io/duplicates.hpp"

namespace dynkern {
namespace {

// Naive reference: compare row i of a with every row of b, column by column.
std::vector<bool> naive_found(const Dataset& a, const Dataset& b) {
  std::vector<bool> out(static_cast<std::size_t>(a.size()), false);
  for (Index i = 0; i < a.size(); ++i) {
    for (Index k = 0; k < b.size() && !out[static_cast<std::size_t>(i)]; ++k) {
      bool same = true;
      for (Index c = 0; c < a.X.cols(); ++c) same = same && a.X(i, c) == b.X(k, c);
      for (Index c = 0; c < a.tau.cols(); ++c) same = same && a.tau(i, c) == b.tau(k, c);
      out[static_cast<std::size_t>(i)] = same;
    }
  }
  return out;
}

// Values from a small set, so that random rows collide in some columns.
Dataset coarse(Index n, int N, std::uint64_t seed) {
  Rng rng(seed);
  Dataset d;
  d.dof = N;
  d.X.resize(n, 3 * N);
  d.tau.resize(n, N);
  for (Index i = 0; i < n; ++i) {
    for (Index c = 0; c < d.X.cols(); ++c) d.X(i, c) = std::floor(3.0 * rng.uniform());
    for (Index c = 0; c < N; ++c) d.tau(i, c) = std::floor(2.0 * rng.uniform());
  }
  return d;
}

TEST(Duplicates, MatchesNaiveReference) {
  // N = 1: 3 input + 1 torque columns of values in {0,1,2}/{0,1}: many exact collisions.
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Dataset train = coarse(37, 1, seed);
    const Dataset test = coarse(53, 1, seed + 100);
    const std::vector<bool> got = rows_found_in(test, train);
    const std::vector<bool> want = naive_found(test, train);
    EXPECT_EQ(got, want) << seed;
    long hits = 0;
    for (bool b : want) hits += b;
    EXPECT_GT(hits, 0);            // the test means something: some rows are found ...
    EXPECT_LT(hits, test.size());  // ... and some are not
  }
}

TEST(Duplicates, CopiedRowsFoundPerturbedRowsNot) {
  Rng rng(7);
  Dataset train;
  train.dof = 2;
  train.X.resize(100, 6);
  train.tau.resize(100, 2);
  for (Index i = 0; i < 100; ++i) {
    for (Index c = 0; c < 6; ++c) train.X(i, c) = rng.uniform() - 0.5;
    for (Index c = 0; c < 2; ++c) train.tau(i, c) = 10 * rng.uniform();
  }
  // Test: rows 5, 5 (a duplicate within the test set), 99, then row 7 with one
  // input nudged by one ulp, row 8 with a torque nudged, and row 0 itself.
  Dataset test = select_rows(train, {5, 5, 99, 7, 8, 0});
  test.X(3, 4) = std::nextafter(test.X(3, 4), 1.0);
  test.tau(4, 1) = std::nextafter(test.tau(4, 1), 100.0);
  EXPECT_EQ(rows_found_in(test, train), (std::vector<bool>{true, true, true, false, false, true}));
  EXPECT_EQ(rows_found_in(test, train), naive_found(test, train));
  // n = 1 on either side.
  EXPECT_EQ(rows_found_in(select_rows(train, {42}), train), std::vector<bool>{true});
  EXPECT_EQ(rows_found_in(test, select_rows(train, {99})),
            (std::vector<bool>{false, false, true, false, false, false}));
}

TEST(Duplicates, SignedZeroEqualNanNever) {
  Dataset a;
  a.dof = 1;
  a.X.resize(2, 3);
  a.X << 0.0, 1.0, 2.0,  //
      std::numeric_limits<double>::quiet_NaN(), 1.0, 2.0;
  Dataset b = a;
  b.X(0, 0) = -0.0;
  EXPECT_EQ(rows_found_in(a, b), (std::vector<bool>{true, false}));
  EXPECT_EQ(rows_found_in(a, b), naive_found(a, b));
}

TEST(Duplicates, WithoutTorquesComparesInputs) {
  Dataset train = coarse(30, 1, 11);
  Dataset test = coarse(30, 1, 12);
  train.tau.resize(0, 0);
  test.tau.resize(0, 0);
  EXPECT_EQ(rows_found_in(test, train), naive_found(test, train));
}

TEST(Duplicates, InvalidInput) {
  const Dataset one = coarse(5, 1, 1);
  const Dataset two = coarse(5, 2, 1);
  EXPECT_THROW(rows_found_in(one, two), InvalidArgument);
  Dataset no_tau = one;
  no_tau.tau.resize(0, 0);
  EXPECT_THROW(rows_found_in(one, no_tau), InvalidArgument);
  EXPECT_THROW(select_rows(one, {0, 5}), InvalidArgument);
  EXPECT_THROW(select_rows(one, {-1}), InvalidArgument);
  EXPECT_EQ(select_rows(one, {}).size(), 0);
}

}  // namespace
}  // namespace dynkern
