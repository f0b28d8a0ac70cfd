#pragma once
/// \file
/// The radial basis kernels "rbf" (paper eq. (25)) and "rbfs" (eq. (24)).

#include "dynkern/kernels/point_set.hpp"

namespace dynkern {

/// k_rbf(x, y) = exp(−‖x − y‖² / (2σ)) on the raw 3N-vector x = (q, q̇, q̈)  (eq. 25);
/// ignored joints' q columns are left out of the distance.
class RbfKernel {
 public:
  /// Throws `InvalidArgument` unless σ > 0 (finite) and dof ≥ 1.
  RbfKernel(int dof, double sigma, JointSelection joints);
  RbfKernel(int dof, double sigma) : RbfKernel(dof, sigma, JointSelection(dof)) {}
  /// rbf on general inputs (SPEC §9): rows of `inputs` = d ≥ 1 values of any
  /// meaning, all of them in the distance (dof 0, no joint selection).
  /// Throws `InvalidArgument` unless d ≥ 1 and σ > 0 (finite).
  static RbfKernel general(int inputs, double sigma);

  /// Robot degrees of freedom N (0 on general inputs).
  int dof() const { return joints_.dof(); }
  /// d for general inputs; 0 for the robot layout.
  int general_inputs() const { return inputs_; }
  /// Columns of the raw inputs: 3N, or d on general inputs.
  Index input_count() const { return inputs_ > 0 ? inputs_ : 3 * static_cast<Index>(dof()); }
  /// The kernel parameter σ (> 0).
  double sigma() const { return sigma_; }
  /// The joints whose angles are used.
  const JointSelection& joints() const { return joints_; }

  /// Features [q_a, q̇, q̈] of the rows of X (n × 3N): n × (N_a + 2N); on general
  /// inputs the rows as they are (n × d). Throws `InvalidArgument` if X does
  /// not have `input_count()` columns or holds a non-finite value.
  PointSet prepare(const MatrixCRef& X) const;
  /// As `prepare`, reusing `out`'s storage when its size already fits.
  void prepare_into(const MatrixCRef& X, PointSet& out) const;
  /// Columns of the prepared features, N_a + 2N (d on general inputs).
  Index feature_count() const;
  /// Column-major tile of k(a_i, b_j), see `PolKernel::tile` (same preconditions
  /// and bitwise guarantees). The squared distance is summed by differences, so
  /// k(x, x) = 1 exactly. O(tile·d).
  void tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
            Index ld) const;
  /// k(x, x) = 1.
  double diagonal(const PointSet&, Index) const { return 1.0; }
  /// Flops per entry (FMA = 2, exp counted as 25).
  double flops_per_entry() const;

 private:
  struct GeneralTag {};
  RbfKernel(GeneralTag, int inputs, double sigma) : sigma_(sigma), inputs_(inputs) {}
  JointSelection joints_;
  double sigma_;
  int inputs_ = 0;
};

/// k_rbfs(x, y) = exp(−‖φ(x) − φ(y)‖² / (2σ)), φ(x) = (cos q, sin q, q̇, q̈)  (eq. 24);
/// ignored joints' cos/sin features are left out.
class RbfsKernel {
 public:
  /// Throws `InvalidArgument` unless σ > 0 (finite) and dof ≥ 1.
  RbfsKernel(int dof, double sigma, JointSelection joints);
  RbfsKernel(int dof, double sigma) : RbfsKernel(dof, sigma, JointSelection(dof)) {}

  /// Robot degrees of freedom N.
  int dof() const { return joints_.dof(); }
  /// The kernel parameter σ (> 0).
  double sigma() const { return sigma_; }
  /// The joints whose angles are used.
  const JointSelection& joints() const { return joints_; }

  /// Features φ = [cos q_a, sin q_a, q̇, q̈] (the same layout as `PolKernel`'s):
  /// n × (2N_a + 2N). Throws as `RbfKernel::prepare`.
  PointSet prepare(const MatrixCRef& X) const;
  /// As `prepare`, reusing `out`'s storage when its size already fits.
  void prepare_into(const MatrixCRef& X, PointSet& out) const;
  /// Columns of the prepared features, 2N_a + 2N.
  Index feature_count() const;
  /// Column-major tile of k(a_i, b_j), see `RbfKernel::tile`.
  void tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
            Index ld) const;
  /// k(x, x) = 1.
  double diagonal(const PointSet&, Index) const { return 1.0; }
  /// Flops per entry (FMA = 2, exp counted as 25).
  double flops_per_entry() const;

 private:
  JointSelection joints_;
  double sigma_;
};

}  // namespace dynkern
