// The communicator under mpiexec: the rank-order sum against the sum written
// out by hand, the error agreement, partitions and row gathering.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <stdexcept>

#include "distributed/support.hpp"
#include "dynkern/core/error.hpp"

namespace dynkern {
namespace {

using distributed::AgreedError;
using distributed::Partition;
using testing::world;

// Rank r's value i: not exactly representable sums, so the order shows.
double value(int r, std::size_t i) { return 1.0 / (3.0 + static_cast<double>(r)) + 1e-3 * std::sin(static_cast<double>(i) + r); }

// Σ_r value(r, i) left to right in rank order: the promised bits.
double rank_order_sum(std::size_t i) {
  double acc = value(0, i);
  for (int r = 1; r < world().size(); ++r) acc += value(r, i);
  return acc;
}

void expect_rank_order_sum(std::size_t count) {
  std::vector<double> v(count);
  for (std::size_t i = 0; i < count; ++i) v[i] = value(world().rank(), i);
  world().sum(v.data(), v.size());
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < count; ++i) wrong += v[i] != rank_order_sum(i) ? 1 : 0;
  EXPECT_EQ(wrong, 0u) << "of " << count;
}

TEST(Communicator, SumIsInRankOrderForShortLongAndMultiPieceArrays) {
  expect_rank_order_sum(1);
  expect_rank_order_sum(7);             // fewer values than some P: empty segments
  expect_rank_order_sum(100000);        // reduce-scatter + allgather
  expect_rank_order_sum((1u << 22) + 5);  // more than one piece
}

TEST(Communicator, IntegerSumMaxBroadcastAndGather) {
  const int r = world().rank();
  const int p = world().size();
  std::int64_t n[2] = {r + 1, 1};
  world().sum(n, 2);
  EXPECT_EQ(n[0], static_cast<std::int64_t>(p) * (p + 1) / 2);
  EXPECT_EQ(n[1], p);
  double m[2] = {static_cast<double>(r), -static_cast<double>(r)};
  world().max(m, 2);
  EXPECT_EQ(m[0], p - 1);
  EXPECT_EQ(m[1], 0.0);
  double b[3] = {0, 0, 0};
  if (r == p - 1) b[0] = 1.5, b[1] = -2.0, b[2] = 7.0;
  world().broadcast(b, sizeof b, p - 1);
  EXPECT_EQ(b[0], 1.5);
  EXPECT_EQ(b[2], 7.0);
  // Rank r contributes r values r, r, …; the concatenation is in rank order.
  const std::vector<double> mine(static_cast<std::size_t>(r), static_cast<double>(r));
  std::vector<std::size_t> counts;
  const std::vector<double> all = world().gather(mine.data(), mine.size(), &counts);
  std::vector<double> expected;
  for (int q = 0; q < p; ++q) expected.insert(expected.end(), static_cast<std::size_t>(q), static_cast<double>(q));
  EXPECT_EQ(all, expected);
  ASSERT_EQ(counts.size(), static_cast<std::size_t>(p));
  EXPECT_EQ(counts.back(), static_cast<std::size_t>(p - 1));
  const std::vector<std::int64_t> ids = world().gather(static_cast<std::int64_t>(10 * r));
  for (int q = 0; q < p; ++q) EXPECT_EQ(ids[static_cast<std::size_t>(q)], 10 * q);
}

TEST(Communicator, AnErrorOnTheLastRankEndsEveryRankWithItsMessageAndKind) {
  const int last = world().size() - 1;
  try {
    world().run([&] {
      if (world().rank() == last) throw DataError("train.csv:17: column 'qd3': not a number ('abc')");
    });
    ADD_FAILURE() << "no exception";
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(), "train.csv:17: column 'qd3': not a number ('abc')");
    const auto* agreed = dynamic_cast<const AgreedError*>(&e);
    if (world().size() > 1) {
      ASSERT_NE(agreed, nullptr);
      EXPECT_EQ(agreed->origin(), last);
    }
  }
}

TEST(Communicator, TheLowestFailingRankWinsAndKindsSurvive) {
  if (world().size() < 2) GTEST_SKIP() << "needs two ranks";
  try {
    world().run([&] {
      if (world().rank() == 1) throw std::runtime_error("one");
      if (world().rank() == 0) throw IoError("zero");
    });
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_STREQ(e.what(), "zero");
  }
  try {
    world().run([&] {
      if (world().rank() == 1) throw InvalidArgument("sigma: expected a finite value > 0, got -1");
    });
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(dynamic_cast<const InvalidArgument*>(&e), nullptr);
    EXPECT_STREQ(e.what(), "sigma: expected a finite value > 0, got -1");
  }
  try {
    world().run([&] {
      if (world().rank() == 1) throw std::bad_alloc();
    });
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "out of memory");
  }
  // No error: everyone returns.
  EXPECT_NO_THROW(world().run([] {}));
}

TEST(Communicator, PartitionsSplitEvenlyAndValidate) {
  const int p = world().size();
  for (Index n : {Index{0}, Index{1}, Index{2}, Index{7}, Index{1000003}}) {
    const Partition part = distributed::even_partition(world(), n);
    EXPECT_NO_THROW(part.validate());
    std::int64_t count = part.count;
    world().sum(&count, 1);
    EXPECT_EQ(count, n);
    // ⌊r·n/P⌋ written out.
    EXPECT_EQ(part.first, world().rank() * n / p);
  }
  const Partition mine = distributed::partition_of(world(), world().rank() == 0 ? 0 : 5);
  EXPECT_EQ(mine.total, 5 * (p - 1));
  EXPECT_EQ(mine.first, world().rank() == 0 ? 0 : 5 * (world().rank() - 1));
  if (p > 1) {
    Partition bad = mine;
    bad.first += 1;  // a gap
    EXPECT_THROW(bad.validate(), InvalidArgument);
  }
}

TEST(Communicator, GatherRowsCopiesTheRequestedRowsExactly) {
  const Index n = 23;
  Matrix whole(n, 3);
  for (Index i = 0; i < n; ++i) whole.row(i) << 1.0 / (i + 1.0), -0.0, std::sqrt(static_cast<double>(i));
  const Partition part = testing::uneven_partition(n);
  const Matrix local = testing::rows_of(whole, part);
  const std::vector<Index> want = {22, 0, 5, 5, 13};
  const Matrix got = distributed::gather_rows(part, local, want);
  Matrix expected(5, 3);
  for (Index k = 0; k < 5; ++k) expected.row(k) = whole.row(want[static_cast<std::size_t>(k)]);
  EXPECT_TRUE(testing::same_bits(got, expected));
  EXPECT_THROW(distributed::gather_rows(part, local, {n}), InvalidArgument);
}

}  // namespace
}  // namespace dynkern
