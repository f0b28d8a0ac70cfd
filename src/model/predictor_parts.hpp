#pragma once
// The part evaluators of `Predictor` (private). Every kind of model part has
// one: a class derived from `PredictorPart` that copies what it needs from
// the model part at construction (allocating everything) and whose
// `evaluate` adds the part's standardised predictions for one sample to the
// output vector without allocating, locking, throwing or entering OpenMP.
//
// Adding a part kind (e.g. the sparse + low-rank part): write its
// `PredictorPart`, a `make_..._predictor` factory below, and one loop in
// `Predictor::Predictor` (src/model/predictor.cpp) over the model's parts of
// that kind; tests/model/test_predictor.cpp checks every kind against
// `Model::predict` and for allocation-freedom.

#include <cstddef>
#include <memory>

#include "dynkern/model/model.hpp"

namespace dynkern::detail {

class PredictorPart {
 public:
  virtual ~PredictorPart() = default;
  /// f[joint] += this part's prediction of each of its joints for the
  /// (scaled, finite) sample x of 3N values. noexcept, allocation-free.
  virtual void evaluate(const double* x, double* f) noexcept = 0;
  /// Expansion centres (padded) of the part, 0 for other kinds.
  virtual Index centres() const noexcept { return 0; }
  /// Features of the part, 0 for other kinds.
  virtual Index features() const noexcept { return 0; }
  /// Bytes held by the part.
  virtual std::size_t memory_bytes() const noexcept = 0;
};

/// Kernel expansion f(x) = Σ_j α_j k(x, c_j) (exact and Nyström parts).
std::unique_ptr<PredictorPart> make_expansion_predictor(const ExpansionPart& part);
/// Feature-space part f(x) = z(x)ᵀW (random and explicit features).
std::unique_ptr<PredictorPart> make_feature_predictor(const FeaturePart& part);

}  // namespace dynkern::detail
