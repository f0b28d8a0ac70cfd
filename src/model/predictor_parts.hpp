#pragma once
// The part evaluators of `Predictor` (private). Every kind of model part has
// one (its `PartTraits<Kind>::predictor`, src/model/parts/<kind>.cpp): a
// class derived from `PredictorPart` that copies what it needs from the part
// at construction (allocating everything) and whose `evaluate` adds the
// part's standardised predictions for one sample to the output vector
// without allocating, locking, throwing or entering OpenMP.
// tests/model/test_predictor.cpp checks every kind against `Model::predict`
// and for allocation-freedom.

#include <xsimd/xsimd.hpp>

#include <cstddef>

#include "dynkern/core/types.hpp"

namespace dynkern::detail {

class PredictorPart {
 public:
  virtual ~PredictorPart() = default;
  /// f[joint] += this part's prediction of each of its joints for the
  /// (scaled, finite) sample x of 3N values. noexcept, allocation-free.
  virtual void evaluate(const double* x, double* f) noexcept = 0;
  /// Whether `variance` is available (the part keeps its variance factors and
  /// the predictor was built with them).
  virtual bool has_variance() const noexcept = 0;
  /// latent[joint] = the latent variance of each of its joints for the
  /// (scaled, finite) sample x (standardised units, not clipped) and
  /// prior[joint] the prior variance that scales the clip. Only when
  /// `has_variance`. noexcept, allocation-free.
  virtual void variance(const double* x, double* latent, double* prior) noexcept = 0;
  /// Expansion centres (padded) of the part, 0 for other kinds.
  virtual Index centres() const noexcept { return 0; }
  /// Features of the part, 0 for other kinds.
  virtual Index features() const noexcept { return 0; }
  /// Stored training points (sparse + low-rank), 0 for other kinds.
  virtual Index samples() const noexcept { return 0; }
  /// Bytes held by the part.
  virtual std::size_t memory_bytes() const noexcept = 0;
};

// The SIMD layout the evaluators share.
using SimdBatch = xsimd::batch<double>;
inline constexpr Index kSimdLanes = static_cast<Index>(SimdBatch::size);
// Points are padded to a multiple of kPredictorPad rows, so that every tile
// consists of whole groups of SIMD panels (no partial panel: no packing, no
// heap fallback for wide features) and every dot product of whole vectors.
inline constexpr Index kPredictorPad = 32;
static_assert(kPredictorPad % (4 * kSimdLanes) == 0, "the padding must hold whole groups of four vectors");
// Points per kernel tile: the tile's kernel values (2 KiB) stay in L1 while
// they are dotted with the coefficients, so the kernel row never goes to memory.
inline constexpr Index kPredictorBlock = 256;
static_assert(kPredictorBlock % kPredictorPad == 0, "blocks must be whole padding units");

inline Index round_up(Index n, Index m) { return (n + m - 1) / m * m; }

// Σ a[i]·b[i] over len (a multiple of 4·kSimdLanes) values, four vector chains.
inline double simd_dot(const double* a, const double* b, Index len) noexcept {
  SimdBatch s0(0.0), s1(0.0), s2(0.0), s3(0.0);
  for (Index i = 0; i < len; i += 4 * kSimdLanes) {
    s0 = xsimd::fma(SimdBatch::load_unaligned(a + i), SimdBatch::load_unaligned(b + i), s0);
    s1 = xsimd::fma(SimdBatch::load_unaligned(a + i + kSimdLanes), SimdBatch::load_unaligned(b + i + kSimdLanes), s1);
    s2 = xsimd::fma(SimdBatch::load_unaligned(a + i + 2 * kSimdLanes), SimdBatch::load_unaligned(b + i + 2 * kSimdLanes), s2);
    s3 = xsimd::fma(SimdBatch::load_unaligned(a + i + 3 * kSimdLanes), SimdBatch::load_unaligned(b + i + 3 * kSimdLanes), s3);
  }
  alignas(64) double lanes[kSimdLanes];
  ((s0 + s1) + (s2 + s3)).store_aligned(lanes);
  double sum = 0.0;
  for (Index l = 0; l < kSimdLanes; ++l) sum += lanes[l];
  return sum;
}

}  // namespace dynkern::detail
