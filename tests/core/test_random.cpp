// dynkern's RNG against published reference outputs, independent
// reimplementations of the reference C code, and statistical properties.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <set>
#include <vector>

#include "dynkern/core/random.hpp"

namespace {

using dynkern::Rng;
using dynkern::SplitMix64;

// Vigna's reference splitmix64.c / xoshiro256starstar.c, transcribed here
// independently of the library.
struct RefSplitMix {
  std::uint64_t x;
  std::uint64_t next() {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
};

struct RefXoshiro {
  std::uint64_t s[4];
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s[1] * 5, 7) * 9;
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
  }
  void jump() {
    static const std::uint64_t JUMP[] = {0x180ec6d33cfd0aba, 0xd5a61266f0c9392c, 0xa9582618e03fc9aa,
                                         0x39abdc4529b1661c};
    std::uint64_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    for (std::uint64_t word : JUMP)
      for (int b = 0; b < 64; b++) {
        if (word & UINT64_C(1) << b) {
          s0 ^= s[0];
          s1 ^= s[1];
          s2 ^= s[2];
          s3 ^= s[3];
        }
        next();
      }
    s[0] = s0;
    s[1] = s1;
    s[2] = s2;
    s[3] = s3;
  }
};

// Generous acceptance bound for a chi-square statistic with `df` degrees of
// freedom: mean + 6 standard deviations (p far below 1e-6 for a true null).
double chi2_bound(int df) { return df + 6.0 * std::sqrt(2.0 * df); }

TEST(SplitMix64, PublishedReferenceOutputs) {
  // The first five outputs from seed 1234567, as published with the
  // reference algorithm (e.g. Rosetta Code, "Pseudo-random numbers/Splitmix64").
  SplitMix64 sm(1234567);
  const std::uint64_t expected[] = {6457827717110365317ULL, 3203168211198807973ULL, 9817491932198370423ULL,
                                    4593380528125082431ULL, 16408922859458223821ULL};
  for (std::uint64_t e : expected) EXPECT_EQ(sm.next(), e);
}

TEST(SplitMix64, MatchesReferenceCode) {
  for (std::uint64_t seed : {0ULL, 1ULL, 42ULL, 0xFFFFFFFFFFFFFFFFULL}) {
    SplitMix64 sm(seed);
    RefSplitMix ref{seed};
    for (int i = 0; i < 1000; ++i) ASSERT_EQ(sm.next(), ref.next()) << "seed " << seed << " output " << i;
  }
}

TEST(Xoshiro256StarStar, PublishedReferenceOutputs) {
  // xoshiro256** from the state {1, 2, 3, 4} (Rosetta Code's reference values).
  Rng rng = Rng::from_state(1, 2, 3, 4);
  const std::uint64_t expected[] = {11520ULL, 0ULL, 1509978240ULL, 1215971899390074240ULL,
                                    1216172134540287360ULL, 607988272756665600ULL};
  for (std::uint64_t e : expected) EXPECT_EQ(rng.next_u64(), e);
}

TEST(Xoshiro256StarStar, SeedingAndOutputMatchReferenceCode) {
  for (std::uint64_t seed : {0ULL, 7ULL, 123456789ULL}) {
    // The recommended seeding: four consecutive SplitMix64 outputs.
    RefSplitMix sm{seed};
    RefXoshiro ref{{sm.next(), sm.next(), sm.next(), sm.next()}};
    Rng rng(seed);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(rng.state(k), ref.s[k]);
    for (int i = 0; i < 10000; ++i) ASSERT_EQ(rng.next_u64(), ref.next()) << "seed " << seed << " output " << i;
  }
}

TEST(Xoshiro256StarStar, JumpMatchesReferenceCode) {
  Rng rng(99);
  RefXoshiro ref{{rng.state(0), rng.state(1), rng.state(2), rng.state(3)}};
  rng.jump();
  ref.jump();
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(rng.next_u64(), ref.next());
}

TEST(Rng, UniformIsTop53BitsTimesTwoToMinus53) {
  Rng a(5), b(5);
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t x = b.next_u64();
    const double expected = std::ldexp(static_cast<double>(x >> 11), -53);
    ASSERT_EQ(a.uniform(), expected);
  }
}

TEST(Rng, UniformMomentsAndHistogram) {
  Rng rng(2024);
  const int n = 1 << 20;
  const int bins = 64;
  std::vector<double> counts(bins, 0.0);
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
    counts[static_cast<int>(u * bins)] += 1.0;
  }
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  // Standard errors: sqrt(1/12/n) for the mean, sqrt(1/180/n) for the variance.
  EXPECT_NEAR(mean, 0.5, 6.0 * std::sqrt(1.0 / 12.0 / n));
  EXPECT_NEAR(var, 1.0 / 12.0, 6.0 * std::sqrt(1.0 / 180.0 / n));
  const double expected = static_cast<double>(n) / bins;
  double chi2 = 0.0;
  for (double c : counts) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, chi2_bound(bins - 1));
}

TEST(Rng, UniformRangeStaysInsideHalfOpenInterval) {
  Rng rng(3);
  for (int i = 0; i < 100000; ++i) {
    const double x = rng.uniform(-M_PI, M_PI);
    ASSERT_GE(x, -M_PI);
    ASSERT_LT(x, M_PI);
  }
  // An interval one ulp wide: lo + (hi − lo)·u rounds to hi for about half of
  // all u; the result must still be lo, the only double in [lo, hi).
  const double lo = 1.0;
  const double hi = std::nextafter(1.0, 2.0);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(rng.uniform(lo, hi), lo);
  // Mean of a shifted, scaled range.
  double sum = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) sum += rng.uniform(-4.0, 2.0);
  EXPECT_NEAR(sum / n, -1.0, 6.0 * 6.0 * std::sqrt(1.0 / 12.0 / n));
}

TEST(Rng, BoundedSmallRangesAreUniform) {
  Rng rng(11);
  EXPECT_EQ(rng.bounded(1), 0u);
  for (std::uint64_t n : {2ULL, 3ULL, 7ULL, 10ULL}) {
    const int draws = 60000;
    std::vector<double> counts(n, 0.0);
    for (int i = 0; i < draws; ++i) {
      const std::uint64_t v = rng.bounded(n);
      ASSERT_LT(v, n);
      counts[v] += 1.0;
    }
    const double expected = static_cast<double>(draws) / static_cast<double>(n);
    double chi2 = 0.0;
    for (double c : counts) chi2 += (c - expected) * (c - expected) / expected;
    EXPECT_LT(chi2, chi2_bound(static_cast<int>(n) - 1)) << "n = " << n;
  }
}

TEST(Rng, BoundedLargeRangeHasNoModuloBias) {
  // n = 3·2^62: x mod n would put half of all draws in the lowest third; an
  // unbiased draw puts a third there. Rejection happens for 1/4 of draws here.
  Rng rng(12);
  const std::uint64_t n = 3ULL << 62;
  const int draws = 90000;
  double counts[3] = {0, 0, 0};
  for (int i = 0; i < draws; ++i) {
    const std::uint64_t v = rng.bounded(n);
    ASSERT_LT(v, n);
    counts[v >> 62] += 1.0;
  }
  double chi2 = 0.0;
  for (double c : counts) chi2 += (c - draws / 3.0) * (c - draws / 3.0) / (draws / 3.0);
  EXPECT_LT(chi2, chi2_bound(2));
  // The largest n: every 64-bit value but one.
  for (int i = 0; i < 1000; ++i) ASSERT_LT(rng.bounded(~0ULL), ~0ULL);
}

TEST(Rng, NormalMomentsAndKolmogorovSmirnov) {
  Rng rng(777);
  const int n = 200000;
  std::vector<double> x(n);
  double m1 = 0.0, m2 = 0.0, m3 = 0.0, m4 = 0.0;
  for (int i = 0; i < n; ++i) {
    x[i] = rng.normal();
    ASSERT_TRUE(std::isfinite(x[i]));
    m1 += x[i];
    m2 += x[i] * x[i];
    m3 += x[i] * x[i] * x[i];
    m4 += x[i] * x[i] * x[i] * x[i];
  }
  m1 /= n;
  m2 /= n;
  m3 /= n;
  m4 /= n;
  // Standard errors of the raw moments of N(0,1): sqrt(Var(x^k)/n) with
  // Var(x)=1, Var(x^2)=2, Var(x^3)=15, Var(x^4)=96.
  EXPECT_NEAR(m1, 0.0, 6.0 * std::sqrt(1.0 / n));
  EXPECT_NEAR(m2, 1.0, 6.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m3, 0.0, 6.0 * std::sqrt(15.0 / n));
  EXPECT_NEAR(m4, 3.0, 6.0 * std::sqrt(96.0 / n));
  // Kolmogorov–Smirnov against Φ(x) = erfc(−x/√2)/2.
  std::sort(x.begin(), x.end());
  double d = 0.0;
  for (int i = 0; i < n; ++i) {
    const double cdf = 0.5 * std::erfc(-x[i] / std::sqrt(2.0));
    d = std::max({d, cdf - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - cdf});
  }
  // P(√n·D > 1.95) ≈ 1e-3; 2.5 keeps a fixed-seed test far from the edge.
  EXPECT_LT(std::sqrt(static_cast<double>(n)) * d, 2.5);
}

TEST(Rng, NormalPairsAndSpare) {
  // Deviates come in pairs: discarding the spare makes the next call draw
  // fresh uniforms, so the third deviate of one generator is the first of a
  // pair and the stream differs from one that used the spare.
  Rng a(8), b(8);
  const double a1 = a.normal();
  const double a2 = a.normal();
  EXPECT_EQ(b.normal(), a1);
  b.discard_normal_spare();
  EXPECT_NE(b.normal(), a2);
  // Normal deviates are reproducible from the seed.
  Rng c(8);
  EXPECT_EQ(c.normal(), a1);
  EXPECT_EQ(c.normal(), a2);
}

TEST(RngStreams, DependOnlyOnSeedAndIndex) {
  Rng a(42, 17);
  Rng other(42, 16);
  for (int i = 0; i < 100; ++i) other.next_u64();  // using another stream changes nothing
  Rng b(42, 17);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(RngStreams, DistinctPairsGiveDistinctStreams) {
  // First outputs of many (seed, stream) pairs, including the ones a careless
  // seed + stream combination would collide on (1,0) vs (0,1).
  std::set<std::uint64_t> first;
  int pairs = 0;
  for (std::uint64_t seed = 0; seed < 64; ++seed) {
    for (std::uint64_t stream = 0; stream < 64; ++stream) {
      first.insert(Rng(seed, stream).next_u64());
      ++pairs;
    }
  }
  EXPECT_EQ(static_cast<int>(first.size()), pairs);
  EXPECT_NE(Rng(5, 0).next_u64(), Rng(5).next_u64());
}

TEST(RngStreams, NeighbouringStreamsAreUncorrelated) {
  // Pearson correlation of paired uniforms from streams i and i+1 of one
  // seed, and from the same stream index of neighbouring seeds.
  const int n = 100000;
  auto correlation = [&](Rng x, Rng y) {
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    for (int i = 0; i < n; ++i) {
      const double u = x.uniform();
      const double v = y.uniform();
      sx += u;
      sy += v;
      sxx += u * u;
      syy += v * v;
      sxy += u * v;
    }
    const double cov = sxy / n - sx / n * sy / n;
    return cov / std::sqrt((sxx / n - sx / n * sx / n) * (syy / n - sy / n * sy / n));
  };
  const double bound = 6.0 / std::sqrt(static_cast<double>(n));
  for (std::uint64_t i : {0ULL, 1ULL, 1000ULL}) {
    EXPECT_LT(std::abs(correlation(Rng(9, i), Rng(9, i + 1))), bound) << "stream " << i;
    EXPECT_LT(std::abs(correlation(Rng(i, 3), Rng(i + 1, 3))), bound) << "seed " << i;
  }
}

TEST(RngStreams, FirstDrawsAcrossStreamsAreUniform) {
  // Work unit i typically takes only a few draws from stream i: the first
  // draw over consecutive streams must itself be uniform.
  const int streams = 1 << 18;
  const int bins = 64;
  std::vector<double> counts(bins, 0.0);
  for (int i = 0; i < streams; ++i) counts[static_cast<int>(Rng(1, static_cast<std::uint64_t>(i)).uniform() * bins)] += 1.0;
  const double expected = static_cast<double>(streams) / bins;
  double chi2 = 0.0;
  for (double c : counts) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, chi2_bound(bins - 1));
}

TEST(Shuffle, IsAPermutationAndDeterministic) {
  for (dynkern::Index n : {0, 1, 2, 5, 1000}) {
    Rng a(31), b(31);
    const auto p = dynkern::random_permutation(n, a);
    const auto q = dynkern::random_permutation(n, b);
    ASSERT_EQ(static_cast<dynkern::Index>(p.size()), n);
    EXPECT_EQ(p, q);
    std::vector<dynkern::Index> sorted = p;
    std::sort(sorted.begin(), sorted.end());
    for (dynkern::Index i = 0; i < n; ++i) ASSERT_EQ(sorted[static_cast<std::size_t>(i)], i);
  }
}

TEST(Shuffle, AllPermutationsOfFourEquallyLikely) {
  Rng rng(123);
  const int draws = 240000;
  std::map<std::array<int, 4>, double> counts;
  for (int t = 0; t < draws; ++t) {
    std::array<int, 4> v = {0, 1, 2, 3};
    dynkern::shuffle(std::span<int>(v), rng);
    counts[v] += 1.0;
  }
  ASSERT_EQ(counts.size(), 24u);
  const double expected = draws / 24.0;
  double chi2 = 0.0;
  for (const auto& [perm, c] : counts) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, chi2_bound(23));
  // Every element lands in every position equally often (a classic
  // off-by-one in Fisher–Yates breaks this).
  Rng rng2(124);
  std::vector<std::vector<double>> position(5, std::vector<double>(5, 0.0));
  for (int t = 0; t < 50000; ++t) {
    std::vector<int> v = {0, 1, 2, 3, 4};
    dynkern::shuffle(std::span<int>(v), rng2);
    for (int i = 0; i < 5; ++i) position[static_cast<std::size_t>(v[static_cast<std::size_t>(i)])][static_cast<std::size_t>(i)] += 1.0;
  }
  double chi2p = 0.0;
  for (const auto& row : position)
    for (double c : row) chi2p += (c - 10000.0) * (c - 10000.0) / 10000.0;
  EXPECT_LT(chi2p, chi2_bound(16));
}

}  // namespace
