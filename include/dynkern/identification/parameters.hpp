#pragma once
/// \file
/// Names and index helpers for the standard parameters of a serial chain
/// (SPEC §7, docs/identification.md; `kLinkParameters`,
/// `kJointFrictionParameters` and `parameter_count` in robot/robot.hpp), and
/// the physical-consistency test of one link.
///
/// Layout of π (13N entries for N joints), the columns of the regressor
/// Y(q, q̇, q̈) (N × 13N, robot/regressor.hpp):
///
///     π = [π_1 … π_N, b_1, c_1, o_1, …, b_N, c_N, o_N]
///     π_i = [m, m·c_x, m·c_y, m·c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz]
///
/// with I the inertia tensor of link i about the origin of its frame, in the
/// frame's axes (I_xy is the tensor's entry (1, 2), i.e. −∫xy dm), and per
/// joint j the viscous coefficient b_j (column q̇_j), the Coulomb coefficient
/// c_j (column sign(q̇_j)) and a constant offset o_j (column 1).
///
/// Physical consistency (Wensing, Kim & Slotine 2017, "Linear matrix
/// inequalities for physically consistent inertial parameter identification",
/// RA-L 3(1), eq. (10)): link i's parameters belong to some rigid body (a
/// non-negative mass distribution) iff its pseudo-inertia
///
///     J_i = [[½ tr(I)·1₃ − I, h], [hᵀ, m]]       (4 × 4, h = m·c)
///
/// is positive semi-definite; its top-left block is the second moment
/// ∫ r rᵀ dm about the frame origin.

#include <string>
#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/robot/robot.hpp"

namespace dynkern {


/// One joint's friction term, in the order of the layout.
enum class FrictionTerm {
  Viscous = 0,  ///< b_j, column q̇_j (N·m·s/rad or N·s/m)
  Coulomb = 1,  ///< c_j, column sign(q̇_j) (N·m or N)
  Offset = 2,   ///< o_j, column 1 (N·m or N)
};

/// Index in π of entry k (0 … 9, the order of π_i) of link `link` (0-based).
inline Index link_parameter_index(int link, int k) { return Index{kLinkParameters} * link + k; }

/// Index in π of joint `joint`'s (0-based) friction term `term`.
inline Index friction_parameter_index(int dof, int joint, FrictionTerm term) {
  return Index{kLinkParameters} * dof + Index{kJointFrictionParameters} * joint + static_cast<int>(term);
}

/// The name of π's entry k for a robot with `dof` joints, 1-based as the
/// data columns: "link3.m", "link3.mcx", "link3.Ixy", "joint2.viscous",
/// "joint2.coulomb", "joint2.offset". Throws `InvalidArgument` unless
/// 0 ≤ k < 13·dof.
std::string standard_parameter_name(int dof, Index k);

/// Which groups of regressor columns a model uses (`--mean-terms`).
struct MeanTerms {
  bool rigid = true;    ///< the 10 inertial parameters of every link
  bool viscous = true;  ///< b_j
  bool coulomb = true;  ///< c_j
  bool offset = true;   ///< o_j

  /// Parses a comma-separated subset of "rigid,viscous,coulomb,offset"
  /// (each at most once, at least one). Throws `InvalidArgument` naming
  /// `option` ("--mean-terms: expected a comma-separated subset of
  /// rigid,viscous,coulomb,offset, got 'rigid,foo'").
  static MeanTerms parse(const std::string& text, const std::string& option = "mean terms");
  /// The terms as parse() reads them ("rigid,viscous,coulomb,offset").
  std::string to_string() const;
  /// The indices in π of the columns used, ascending. O(N).
  std::vector<Index> columns(int dof) const;
};

/// The 4 × 4 pseudo-inertia J of one link's 10 standard parameters
/// (`link` has 10 entries; throws `InvalidArgument` otherwise). O(1).
Matrix pseudo_inertia(const VectorCRef& link);

/// The inverse map: the 10 standard parameters of a symmetric 4 × 4 J (its
/// lower triangle is read). Throws `InvalidArgument` unless J is 4 × 4. O(1).
Vector link_parameters_from_pseudo_inertia(const MatrixCRef& pseudo);

/// The eigenvalues of a link's pseudo-inertia, ascending (kg·m², kg·m and kg
/// mixed; their signs are what matters). O(1).
Vector pseudo_inertia_eigenvalues(const VectorCRef& link);

/// Whether a link's parameters are physically consistent: the smallest
/// eigenvalue of J is ≥ −tolerance·(largest |eigenvalue|), tolerance ≥ 0
/// (0: exactly positive semi-definite as computed). O(1).
bool is_physically_consistent(const VectorCRef& link, double tolerance = 0.0);

}  // namespace dynkern
