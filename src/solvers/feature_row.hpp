#pragma once
// One sample's features z(x) of a `FeatureMap` into preallocated storage
// (private; the real-time predictor's feature path). Computes the same
// quantities as `evaluate_features` (the layout [Gaussian | pol exact | pol
// product | pol angle], each block [cos …, sin …]) for one row, with every
// buffer allocated by the constructor; sums run in another order than
// `evaluate_features`' matrix products, so the results agree to rounding.

#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/solvers/random_features.hpp"

namespace dynkern::detail {

class FeatureRow {
 public:
  /// Copies (and transposes) the map's parameters and allocates the scratch
  /// memory. The map must be valid (`FeatureMap::validate`).
  explicit FeatureRow(const FeatureMap& map);

  /// D, the number of features.
  Index dimension() const { return dimension_; }
  /// N, the robot's degrees of freedom.
  int dof() const { return dof_; }
  /// Bytes held.
  std::size_t memory_bytes() const;

  /// z (D values) = the map's features of the sample x (3N raw values, or d
  /// on general inputs; finite: the caller checks). No allocation, no exception, no OpenMP.
  /// O(D·d).
  void evaluate(const double* x, double* z) noexcept;

 private:
  // The steps of `evaluate`: the pol blocks' a-vector into av_, then each
  // block of z (the Gaussian and exact pol ones return the columns written).
  void fill_av(const double* qd, const double* qdd) noexcept;
  Index gaussian_block(const double* q, const double* qd, double* z) noexcept;
  Index pol_exact_block(const double* q, double* z) noexcept;
  void random_pol_blocks(const double* q, double* z) noexcept;

  int dof_ = 0;
  int general_inputs_ = 0;  // rbf on general inputs: d (φ = x); 0 for the robot layout
  Index dimension_ = 0;
  std::vector<int> active_;  // 0-based used joints
  // Gaussian block: φ (raw [q_a, q̇, q̈] for rbf, [cos q_a, sin q_a, q̇, q̈] otherwise).
  bool gaussian_trig_ = true;
  Index gaussian_pairs_ = 0;
  double gaussian_scale_ = 0.0;
  Matrix gaussian_t_;  // P × d: the frequencies transposed (column f contiguous over pairs)
  Vector phi_;         // d
  // Exact pol block.
  bool pol_exact_ = false;
  double pol_exact_scale_ = 0.0;
  double pol_c_ = 0.0;     // (σ/(1+σ))^{N_a}
  double pol_inv_ = 0.0;   // 1/√(1+σ)
  double pol_rs_ = 0.0;    // √σ
  Vector t3_, t6_, n3_, n6_, psi_;
  // Random pol blocks.
  Index product_pairs_ = 0, angle_pairs_ = 0;
  double product_scale_ = 0.0, angle_scale_ = 0.0;
  Matrix product_freq_t_;  // R₁ × N_a
  Matrix product_sign_t_;  // R₁ × p
  Matrix angle_freq_t_;    // R₂ × N_a
  Vector av_;              // p: (q̈/√N, q̇⊗q̇/N)
  Vector angles_;          // N_a: the used joint angles
  // Shared scratch: arguments, projections, cos and sin (padded to whole SIMD vectors).
  Vector arg_, proj_, cos_, sin_;
};

}  // namespace dynkern::detail
