#pragma once
/// \file
/// Random serial revolute robots with physically feasible parameters drawn
/// from bounded uniform ranges (paper §IV, SPEC §4; ranges in docs/robot.md).

#include <cstdint>

#include <Eigen/Core>

#include "dynkern/robot/range.hpp"
#include "dynkern/robot/robot.hpp"

namespace dynkern {

/// How the friction ranges of `RandomRobotOptions` are read.
enum class FrictionScaling {
  /// Fractions of each joint's own torque range, so that friction matters
  /// about equally for every joint and every N: with τ_ref,i the largest
  /// |τ_i| of the rigid-body torques over a fixed probe set of 256 states
  /// (uniform, q ∈ [−π, π], q̇ ∈ ±2 rad/s, q̈ ∈ ±4 rad/s², drawn from the
  /// robot's own stream), b_i = β_i·τ_ref,i / (2 rad/s) and c_i = γ_i·τ_ref,i
  /// with β_i from `viscous` and γ_i from `coulomb`: at 2 rad/s the viscous
  /// part is β_i of the joint's torque range.
  Relative,
  /// Absolute coefficients: b_i (N·m·s/rad) from `viscous`, c_i (N·m) from `coulomb`.
  Absolute,
};

/// The ranges of a random robot's parameters, per link, all uniform. The
/// defaults describe arms of a few tenths of a metre per link with masses
/// of a few kilograms.
struct RandomRobotOptions {
  Range a{0.1, 0.5};             ///< DH link length a (m)
  Range alpha{-1.5707963267948966, 1.5707963267948966};  ///< DH twist α (rad), [−π/2, π/2]
  Range d{0.0, 0.4};             ///< DH offset d (m)
  Range theta_offset{-3.141592653589793, 3.141592653589793};  ///< DH θ offset (rad), [−π, π]
  Range mass{0.5, 5.0};          ///< link mass (kg)
  /// Margin (m) by which the centre-of-mass box extends beyond the link's
  /// bounding box (the box spanned by origins i−1 and i in frame i).
  double com_margin = 0.05;
  /// Mass spreads s_k (m) along the principal axes: second moments
  /// Σ_k = m·s_k², principal moments I_1 = Σ_2 + Σ_3, I_2 = Σ_1 + Σ_3,
  /// I_3 = Σ_1 + Σ_2, which satisfy the triangle inequality by construction
  /// (they are those of a real mass distribution).
  Range spread{0.02, 0.15};
  /// How `viscous` and `coulomb` are read (default: relative to each joint's torque range).
  FrictionScaling friction_scaling = FrictionScaling::Relative;
  Range viscous{0.05, 0.15};     ///< viscous friction: β (relative) or b (N·m·s/rad, absolute)
  Range coulomb{0.05, 0.15};     ///< Coulomb friction: γ (relative) or c (N·m, absolute)
  /// Gravity in the base frame (m/s²): 9.81 along −z (SPEC §4).
  Eigen::Vector3d gravity = RobotModel::standard_gravity();

  /// Throws `InvalidArgument` naming the option unless every range is
  /// finite with lo ≤ hi, mass.lo > 0, spread.lo > 0, com_margin ≥ 0,
  /// friction ranges ≥ 0 and gravity finite.
  void validate() const;
};

/// A random robot with `dof` joints (≥ 1) that depends only on (seed, dof)
/// and the options: link i's parameters are drawn, in a documented order
/// (docs/robot.md), from dynkern's `Rng` stream of (seed, dof). Inertias are
/// R·diag(I_1, I_2, I_3)·Rᵀ: principal tensors turned by a uniformly random
/// rotation (Shoemake's quaternion method). Friction coefficients are always
/// drawn; they act only where friction is switched on. O(N).
RobotModel random_robot(int dof, std::uint64_t seed, const RandomRobotOptions& options = {});

}  // namespace dynkern
