#pragma once
/// \file
/// The structured kernel "pol" (paper eqs. (19)–(21), SPEC §2).

#include "dynkern/kernels/point_set.hpp"

namespace dynkern {

/// k_σ(q_x, q_y) = Π_i (cos Δ_i + σ)/(1 + σ) − (σ/(1+σ))^{N_a} + 1        (eq. 21)
/// k_pol(x, y)   = (⟨q̈_x, q̈_y⟩/N + (⟨q̇_x, q̇_y⟩/N)²)·k_σ² + k_σ − 1      (eq. 20,
/// with the acceleration term multiplied by k_σ² as eq. (19) requires), where the
/// product runs over the N_a joints whose angle is used (all N by default) and
/// Δ_i = q_{x,i} − q_{y,i}. The function space has the explicit finite feature map
/// of SPEC §2. Inputs: x = (q, q̇, q̈), q in radians.
class PolKernel {
 public:
  /// Throws `InvalidArgument` unless σ > 0 (finite) and dof ≥ 1.
  PolKernel(int dof, double sigma, JointSelection joints);
  PolKernel(int dof, double sigma) : PolKernel(dof, sigma, JointSelection(dof)) {}

  /// Robot degrees of freedom N.
  int dof() const { return joints_.dof(); }
  /// The kernel parameter σ (> 0).
  double sigma() const { return sigma_; }
  /// The joints whose angles are used.
  const JointSelection& joints() const { return joints_; }

  /// Features [cos q_a, sin q_a, q̇, q̈] (a = used joints, ascending) of the rows of
  /// X (n × 3N, columns q, q̇, q̈): n × (2N_a + 2N). Throws `InvalidArgument` if X
  /// does not have 3N columns or holds a non-finite value. O(n·N).
  PointSet prepare(const MatrixCRef& X) const;
  /// As `prepare`, reusing `out`'s storage when its size already fits (no
  /// allocation then: the real-time path).
  void prepare_into(const MatrixCRef& X, PointSet& out) const;
  /// Columns of the prepared features, 2N_a + 2N.
  Index feature_count() const;

  /// out[i − i0 + (j − j0)·ld] = k(a_i, b_j) for i ∈ [i0, i1), j ∈ [j0, j1):
  /// one column-major tile, vectorised over i (over j when the tile has fewer
  /// rows than SIMD lanes). Preconditions: a and b prepared by this kernel,
  /// 0 ≤ i0 ≤ i1 ≤ a.size(), 0 ≤ j0 ≤ j1 ≤ b.size(), ld ≥ i1 − i0. Each entry's
  /// bits depend only on a_i and b_j (not on the tile, its position or the
  /// thread) and k(a_i, b_j) has the same bits as k(b_j, a_i).
  /// O((i1 − i0)(j1 − j0)·N).
  void tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
            Index ld) const;

  /// k(a_i, a_i) = (‖q̈‖²/N + (‖q̇‖²/N)²)(2 − c)² + 1 − c with c = (σ/(1+σ))^{N_a},
  /// in closed form (cos 0 = 1); may differ from `tile`'s diagonal by rounding. O(N).
  double diagonal(const PointSet& a, Index i) const;

  /// Floating-point operations per kernel entry, an FMA counted as 2 (for
  /// benchmark counters).
  double flops_per_entry() const;

 private:
  friend class MklKernel;  // shares the constants below
  JointSelection joints_;
  double sigma_;
  double inv_pow_;   ///< (1+σ)^{−N_a}, computed once (not per tile)
  double constant_;  ///< (σ/(1+σ))^{N_a}, the all-σ term removed in eq. (21)
};

}  // namespace dynkern
