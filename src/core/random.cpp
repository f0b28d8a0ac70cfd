// Compiled with -ffp-contract=off (src/core/CMakeLists.txt): the conversions
// below must give the same doubles whether or not the CPU has FMA.
#include "dynkern/core/random.hpp"

#include <cmath>
#include <numeric>

namespace dynkern {

namespace {
// Unsigned 128-bit product, the heart of Lemire's bounded draw.
__extension__ typedef unsigned __int128 Uint128;
}  // namespace

void Rng::seed_from(SplitMix64& sm) {
  for (std::uint64_t& word : s_) word = sm.next();
  // SplitMix64 is a bijection of its counter, so four consecutive outputs are
  // never all zero; keep the guard for the reference's sake.
  if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = 1;
}

Rng::Rng(std::uint64_t seed) {
  SplitMix64 sm(seed);
  seed_from(sm);
}

Rng::Rng(std::uint64_t seed, std::uint64_t stream) {
  // Hash (seed, stream) into one SplitMix64 starting point: mixing the seed,
  // adding the stream index and mixing again keeps distinct streams of one
  // seed distinct (both steps are bijections) and scatters them over 2^64, so
  // their 4-word seeding windows overlap with probability ~2^-62.
  SplitMix64 sm(SplitMix64::mix(SplitMix64::mix(seed ^ 0x6A09E667F3BCC909ULL) + stream));
  seed_from(sm);
}

Rng Rng::from_state(std::uint64_t s0, std::uint64_t s1, std::uint64_t s2, std::uint64_t s3) {
  Rng rng;
  rng.s_[0] = s0;
  rng.s_[1] = s1;
  rng.s_[2] = s2;
  rng.s_[3] = s3;
  return rng;
}

double Rng::uniform(double lo, double hi) {
  const double r = lo + (hi - lo) * uniform();
  return r < hi ? r : std::nextafter(hi, lo);
}

std::uint64_t Rng::bounded(std::uint64_t n) {
  Uint128 m = static_cast<Uint128>(next_u64()) * n;
  auto low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;  // 2^64 mod n
    while (low < threshold) {
      m = static_cast<Uint128>(next_u64()) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u = 0.0;
  double v = 0.0;
  double s = 0.0;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double m = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * m;
  has_spare_ = true;
  return u * m;
}

void Rng::jump() {
  static constexpr std::uint64_t kJump[] = {0x180EC6D33CFD0ABAULL, 0xD5A61266F0C9392CULL,
                                            0xA9582618E03FC9AAULL, 0x39ABDC4529B1661CULL};
  std::uint64_t t[4] = {0, 0, 0, 0};
  for (const std::uint64_t word : kJump) {
    for (int b = 0; b < 64; ++b) {
      if ((word & (std::uint64_t{1} << b)) != 0) {
        for (int k = 0; k < 4; ++k) t[k] ^= s_[k];
      }
      next_u64();
    }
  }
  for (int k = 0; k < 4; ++k) s_[k] = t[k];
  has_spare_ = false;
}

std::vector<Index> random_permutation(Index n, Rng& rng) {
  std::vector<Index> p(static_cast<std::size_t>(n > 0 ? n : 0));
  std::iota(p.begin(), p.end(), Index{0});
  shuffle(std::span<Index>(p), rng);
  return p;
}

}  // namespace dynkern
