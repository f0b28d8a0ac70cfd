#pragma once
/// \file
/// dynkern's deterministic random numbers.
///
/// Every random quantity in dynkern (robots, states, noise, fold shuffles,
/// Nyström centres, random features) comes from these generators and these
/// conversions, never from `std::` distributions, whose output is
/// implementation-defined. The integer streams are fully specified
/// (SplitMix64, xoshiro256**) and identical on every platform; the
/// conversions to doubles use only exact operations, plus `std::log` and
/// `std::sqrt` for normal deviates (`sqrt` is correctly rounded by IEEE 754;
/// `log` is glibc's, so normal deviates are bitwise reproducible wherever the
/// same libm is used).
///
/// Parallel work stays deterministic at any thread count by giving every unit
/// of work (a sample, a tile, a fold) its own stream, `Rng(seed, stream)`,
/// whose output depends only on `(seed, stream)` and not on which thread runs
/// it or in which order.

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "dynkern/core/types.hpp"

namespace dynkern {

/// SplitMix64 (Steele, Lea & Flood 2014; Vigna's reference `splitmix64.c`):
/// a 64-bit counter passed through a bijective mixing function. Used to turn
/// one seed into xoshiro256** state. Period 2⁶⁴.
class SplitMix64 {
 public:
  /// Starts the sequence at `seed` (any value, 0 included).
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}

  /// The next 64-bit output. O(1).
  std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ULL;
    return mix(state_);
  }

  /// SplitMix64's finaliser: a bijection of 64-bit words whose output bits
  /// each depend on every input bit.
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t state_;
};

/// xoshiro256** 1.0 (Blackman & Vigna 2018): 256 bits of state, period
/// 2²⁵⁶ − 1, fast and statistically strong; the generator behind every random
/// number in dynkern. Copyable value type; not thread-safe (give each thread
/// or each work unit its own stream).
class Rng {
 public:
  /// A generator whose state is four consecutive SplitMix64 outputs from
  /// `seed` (the seeding Vigna recommends; never the all-zero state).
  explicit Rng(std::uint64_t seed);

  /// Stream `stream` of `seed`: a generator whose output depends only on the
  /// pair. Different pairs give statistically independent sequences (the
  /// pair is hashed through SplitMix64 into a fresh 256-bit state), so
  /// work unit i of a parallel loop can draw from `Rng(seed, i)` and the
  /// result is the same at every thread count. O(1).
  Rng(std::uint64_t seed, std::uint64_t stream);

  /// A generator with the given raw state (not all zero). For tests against
  /// the reference implementation; prefer the seeding constructors.
  static Rng from_state(std::uint64_t s0, std::uint64_t s1, std::uint64_t s2, std::uint64_t s3);

  /// The next 64-bit output (the reference `next()`). O(1).
  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform double in [0, 1): the top 53 bits of `next_u64()` times 2⁻⁵³
  /// (exact; every multiple of 2⁻⁵³ in [0, 1) equally likely).
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

  /// Uniform double in [lo, hi): lo + (hi − lo)·u, with the rare result that
  /// rounds up to `hi` moved to the largest double below `hi`.
  /// Precondition: lo < hi, both finite, hi − lo finite (callers validate).
  double uniform(double lo, double hi);

  /// Uniform integer in [0, n), unbiased (Lemire 2019, "Fast random integer
  /// generation in an interval": one multiplication, rejection only in the
  /// rare biased zone). Precondition: n ≥ 1. Expected O(1).
  std::uint64_t bounded(std::uint64_t n);

  /// A standard normal deviate N(0, 1) by Marsaglia's polar method; deviates
  /// come in pairs, the second is kept for the next call. Expected O(1)
  /// (4/π uniform pairs per accepted pair).
  double normal();

  /// Discards a cached normal deviate, if any (the next `normal()` draws
  /// fresh uniforms).
  void discard_normal_spare() { has_spare_ = false; }

  /// The xoshiro256** jump: advances the state by 2¹²⁸ steps (the reference
  /// `jump()`), equivalent to 2¹²⁸ calls of `next_u64()`. O(256) steps.
  void jump();

  /// Raw state, s[0..3] of the reference implementation.
  std::uint64_t state(int i) const { return s_[i]; }

 private:
  Rng() = default;
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  void seed_from(SplitMix64& sm);

  std::uint64_t s_[4] = {0, 0, 0, 0};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Shuffles `items` in place by Fisher–Yates (Durstenfeld's form: for
/// i = n−1 … 1 swap item i with item `rng.bounded(i + 1)`), so every
/// permutation is equally likely and the result depends only on the
/// generator's state. O(n).
template <class T>
void shuffle(std::span<T> items, Rng& rng) {
  for (std::size_t i = items.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(rng.bounded(i));
    using std::swap;
    swap(items[i - 1], items[j]);
  }
}

/// A uniformly random permutation of 0 … n−1 (`shuffle` of the identity).
/// Precondition: n ≥ 0. O(n).
std::vector<Index> random_permutation(Index n, Rng& rng);

}  // namespace dynkern
