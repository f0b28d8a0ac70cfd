#pragma once
/// \file
/// The compactly supported taper of the sparse + low-rank solver
/// (solvers/sparse_lowrank.hpp).

#include <string>

namespace dynkern {

/// Wendland's compactly supported radial function φ_{d,k} (Wendland 1995,
/// "Piecewise polynomial, positive definite and compactly supported radial
/// functions of minimal degree", Adv. Comput. Math. 4, 389–396), positive
/// definite in R^d and C^{2k} at the origin, normalised to φ(0) = 1. With
/// ρ = distance / radius and ℓ = ⌊d/2⌋ + k + 1:
///
///     k = 0:  (1 − ρ)₊^ℓ
///     k = 1:  (1 − ρ)₊^{ℓ+1} ((ℓ + 1)ρ + 1)
///     k = 2:  (1 − ρ)₊^{ℓ+2} ((ℓ² + 4ℓ + 3)ρ² + (3ℓ + 6)ρ + 3) / 3
struct WendlandTaper {
  double radius = 1.0;  ///< support radius r (> 0), in the units of the input map
  int dimension = 1;    ///< d ≥ 1: positive definite in R^d
  int smoothness = 1;   ///< k ∈ {0, 1, 2}

  /// ℓ = ⌊d/2⌋ + k + 1.
  int exponent() const { return dimension / 2 + smoothness + 1; }
  /// φ_{d,k}(√squared_distance / radius); exactly 0 at and beyond the radius.
  double of_squared_distance(double squared_distance) const;
  /// True when usable; otherwise false with the reason in `why`.
  bool is_valid(std::string* why) const;
  /// Throws `InvalidArgument` naming the first invalid field.
  void validate() const;
};

}  // namespace dynkern
