#pragma once
/// \file
/// The multiple-kernel combination "mkl" (paper eq. (28), SPEC §2).

#include "dynkern/kernels/pol.hpp"
#include "dynkern/kernels/rbf.hpp"

namespace dynkern {

/// k_mkl = δ·s·k_pol + (1 − δ)·k_rbfs with the trace scale s = n / tr K_pol
/// computed on the training set (tr K_rbfs = n since its diagonal is 1), so
/// both parts carry the same empirical trace. pol and rbfs have their own σ
/// and share the joint selection and the feature layout.
class MklKernel {
 public:
  /// Throws `InvalidArgument` unless σ_pol, σ_rbfs > 0, δ ∈ [0, 1] and the
  /// trace scale is finite and > 0. The scale defaults to 1 until
  /// `with_trace_scale_of` sets it from a training set.
  MklKernel(int dof, double sigma_pol, double sigma_rbfs, double delta, JointSelection joints,
            double trace_scale = 1.0);
  MklKernel(int dof, double sigma_pol, double sigma_rbfs, double delta)
      : MklKernel(dof, sigma_pol, sigma_rbfs, delta, JointSelection(dof)) {}

  /// Robot degrees of freedom N.
  int dof() const { return pol_.dof(); }
  /// σ of the pol part.
  double sigma_pol() const { return pol_.sigma(); }
  /// σ of the rbfs part.
  double sigma_rbfs() const { return rbfs_.sigma(); }
  /// The weight δ ∈ [0, 1] of the pol part.
  double delta() const { return delta_; }
  /// s = n / tr K_pol of the training set (1 until fitted).
  double trace_scale() const { return trace_scale_; }
  /// The joints whose angles both parts use.
  const JointSelection& joints() const { return pol_.joints(); }
  /// The pol part (unscaled).
  const PolKernel& pol() const { return pol_; }
  /// The rbfs part.
  const RbfsKernel& rbfs() const { return rbfs_; }

  /// n / tr K_pol = n / Σ_i k_pol(x_i, x_i) over the prepared training set
  /// `train` (O(n·N)); throws `InvalidArgument` if it is empty.
  double trace_scale_of(const PointSet& train) const;
  /// A copy whose trace scale is `trace_scale_of(train)`.
  MklKernel with_trace_scale_of(const PointSet& train) const;

  /// pol's features [cos q_a, sin q_a, q̇, q̈], shared by both parts.
  PointSet prepare(const MatrixCRef& X) const { return pol_.prepare(X); }
  /// As `prepare`, reusing `out`'s storage when its size already fits.
  void prepare_into(const MatrixCRef& X, PointSet& out) const { pol_.prepare_into(X, out); }
  /// Columns of the prepared features, 2N_a + 2N.
  Index feature_count() const { return pol_.feature_count(); }
  /// Column-major tile of k_mkl(a_i, b_j) (see `PolKernel::tile`), both parts
  /// computed in one pass over the features. O(tile·N).
  void tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
            Index ld) const;
  /// δ·s·k_pol(a_i, a_i) + (1 − δ). O(N).
  double diagonal(const PointSet& a, Index i) const;
  /// Flops per entry (FMA = 2, exp counted as 25).
  double flops_per_entry() const;

 private:
  PolKernel pol_;
  RbfsKernel rbfs_;
  double delta_;
  double trace_scale_;
};

}  // namespace dynkern
