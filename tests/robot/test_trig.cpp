// The simulator's own sin/cos (src/robot/trig.hpp) against the C library's.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "dynkern/core/random.hpp"
#include "robot/trig.hpp"

namespace {

double ulp(double v) {
  const double a = std::abs(v);
  return std::nextafter(a, std::numeric_limits<double>::infinity()) - a;
}

struct Errors {
  double sin_ulp = 0.0, cos_ulp = 0.0, absolute = 0.0;
};

Errors errors_over(double range, int count, std::uint64_t seed) {
  dynkern::Rng rng(seed);
  Errors e;
  for (int i = 0; i < count; ++i) {
    const double x = rng.uniform(-range, range);
    double s = 0.0, c = 0.0;
    dynkern::detail::sincos(x, s, c);
    const double rs = std::sin(x), rc = std::cos(x);
    e.sin_ulp = std::max(e.sin_ulp, std::abs(s - rs) / ulp(rs));
    e.cos_ulp = std::max(e.cos_ulp, std::abs(c - rc) / ulp(rc));
    e.absolute = std::max({e.absolute, std::abs(s - rs), std::abs(c - rc)});
  }
  return e;
}

TEST(Trig, WithinOneUlpOfLibmForJointAngles) {
  for (double range : {std::numbers::pi / 4, std::numbers::pi, 10.0, 100.0}) {
    const Errors e = errors_over(range, 400000, 1);
    EXPECT_LE(e.sin_ulp, 1.0) << "range " << range;
    EXPECT_LE(e.cos_ulp, 1.0) << "range " << range;
  }
}

TEST(Trig, WithinTwoUlpUpToTheFastLimit) {
  const Errors e = errors_over(dynkern::detail::kTrigFastLimit, 400000, 2);
  EXPECT_LE(e.sin_ulp, 2.0);
  EXPECT_LE(e.cos_ulp, 2.0);
  EXPECT_LE(e.absolute, 2.3e-16);
}

TEST(Trig, AccurateNearMultiplesOfHalfPi) {
  // Where sin or cos is tiny the reduction must not lose its relative accuracy.
  for (int k = -2000; k <= 2000; ++k) {
    const double x = k * (std::numbers::pi / 2);
    double s = 0.0, c = 0.0;
    dynkern::detail::sincos(x, s, c);
    const double rs = std::sin(x), rc = std::cos(x);
    EXPECT_LE(std::abs(s - rs), 2.0 * ulp(rs)) << "k = " << k;
    EXPECT_LE(std::abs(c - rc), 2.0 * ulp(rc)) << "k = " << k;
  }
  double s = 1.0, c = 0.0;
  dynkern::detail::sincos(0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
  dynkern::detail::sincos(-0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_TRUE(std::signbit(s));  // sin(−0) = −0
}

TEST(Trig, LargeAndNonFiniteArgumentsFallBackToLibm) {
  for (double x : {1e5 + 1.0, -3e7, 1e300}) {
    double s = 0.0, c = 0.0;
    dynkern::detail::sincos(x, s, c);
    EXPECT_EQ(s, std::sin(x));
    EXPECT_EQ(c, std::cos(x));
  }
  for (double x : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    double s = 0.0, c = 0.0;
    dynkern::detail::sincos(x, s, c);
    EXPECT_TRUE(std::isnan(s));
    EXPECT_TRUE(std::isnan(c));
  }
}

TEST(Trig, ArrayVersionMatchesScalarBitwiseIncludingMixedBlocks) {
  // A block with one out-of-range argument takes the scalar path for all
  // eight; every result equals the scalar function's, bit for bit.
  std::vector<double> x = {0.1, -2.0, 3.0, 1e6, 0.5, -0.25, 7.0, 100.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, -7.0, 8.0};
  x[9] = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> s(x.size()), c(x.size());
  dynkern::detail::sincos_array(x.data(), static_cast<int>(x.size()), s.data(), c.data());
  for (std::size_t i = 0; i < x.size(); ++i) {
    double rs = 0.0, rc = 0.0;
    dynkern::detail::sincos(x[i], rs, rc);
    if (std::isnan(rs)) {
      EXPECT_TRUE(std::isnan(s[i]));
      continue;
    }
    EXPECT_EQ(s[i], rs) << i;
    EXPECT_EQ(c[i], rc) << i;
  }
}

}  // namespace
