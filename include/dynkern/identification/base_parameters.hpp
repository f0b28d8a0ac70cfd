#pragma once
/// \file
/// Base (identifiable) parameters, found numerically (SPEC §7; Gautier 1990,
/// "Numerical calculation of the base inertial parameters of robots"): a
/// column-pivoted QR of the regressor stacked over random states splits the
/// columns into independent ones B and dependent ones D with Y_D = Y_B·K for
/// every state, so that
///
///     τ = Y π = Y_B β,   β = π_B + K π_D,
///
/// and the directions π = (−K w, w) are invisible in every torque. Never a
/// hand-written table.

#include <string>
#include <vector>

#include "dynkern/core/types.hpp"

namespace dynkern {

/// Options of `find_base_parameters`.
struct BaseParameterOptions {
  /// Rank tolerance: after every column is scaled to unit norm, the columns
  /// whose pivot |R_kk| of the column-pivoted QR falls below
  /// `rank_tolerance`·|R_11| are dependent. Structural dependencies give
  /// pivots at rounding level (≈ 1e-15 on random states); 1e-8 leaves seven
  /// orders of magnitude to parameters that random states excite weakly.
  /// A column whose norm is below `rank_tolerance` times the largest column
  /// norm counts as zero (rounding, not excitation). In (0, 1).
  double rank_tolerance = 1e-8;

  /// Throws `InvalidArgument` unless rank_tolerance is in (0, 1).
  void validate() const;
};

/// The split of p parameters into b base and d = p − b dependent ones.
struct BaseParameters {
  Index parameters = 0;            ///< p, the columns examined
  std::vector<Index> independent;  ///< B, ascending (b entries)
  std::vector<Index> dependent;    ///< D, ascending (d entries)
  /// K (b × d): column k of Y_D equals Y_B·K.col(k) for every state.
  Matrix dependency;
  /// |R_kk| / |R_11| of the scaled QR in pivot order (min(rows, p) entries).
  Vector pivots;
  double rank_tolerance = 0;  ///< the tolerance the split was made with
  /// Column norms of the stacked regressor the split was found on (p
  /// entries): the scale `describe` uses to tell rounding from coefficients.
  Vector column_norms;

  /// b, the number of base parameters.
  Index rank() const { return static_cast<Index>(independent.size()); }
  /// The b × p matrix E with β = E·π.
  Matrix combination() const;
  /// A p × d basis of the unidentifiable directions (E·N = 0): row B is −K,
  /// row D the identity.
  Matrix null_space() const;
  /// β = π_B + K π_D for a full parameter vector (p entries; `InvalidArgument`
  /// otherwise).
  Vector base_values(const VectorCRef& pi) const;
  /// One readable line per base parameter, "beta3 = link2.Izz + 0.3*link2.mcx
  /// + 0.09*link2.m", naming parameter k by `names[k]` (p names;
  /// `InvalidArgument` otherwise); coefficients of magnitude below
  /// `drop`·(largest magnitude in that combination, after scaling each
  /// parameter by its column norm) are left out as rounding.
  std::vector<std::string> describe(const std::vector<std::string>& names, double drop = 1e-10) const;
};

/// Finds the base parameters of a stacked regressor (rows: any number of
/// states × joints, p columns). Deterministic (Eigen's ColPivHouseholderQR,
/// no threads). A zero column (see `rank_tolerance`) is dependent with a
/// zero column of K. Throws
/// `InvalidArgument` for an empty or non-finite matrix or invalid options.
/// O(rows·p²).
BaseParameters find_base_parameters(const MatrixCRef& stacked_regressor, const BaseParameterOptions& options = {});

}  // namespace dynkern
