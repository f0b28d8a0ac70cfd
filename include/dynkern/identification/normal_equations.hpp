#pragma once
/// \file
/// Accumulated normal equations of the linear model τ_j = Y_j π, joint by
/// joint (docs/identification.md). Identification never holds the stacked
/// regressor of a data set: it adds Y_jᵀY_j and Y_jᵀτ_j block by block and
/// works on the p × p result (p = 13N for the full layout).

#include <vector>

#include "dynkern/core/types.hpp"

namespace dynkern {

/// The data of a linear least-squares problem min ½‖Wx − t‖², reduced to
/// what every solver here needs: WᵀW (p × p, symmetric), Wᵀt (p), tᵀt and
/// the number of rows of W. The same form carries the Schur complement of a
/// kernel part (SPEC §7: Σ_j Y_jᵀA_j⁻¹Y_j, Σ_j Y_jᵀA_j⁻¹τ_j, Σ_j τ_jᵀA_j⁻¹τ_j).
struct LeastSquaresProblem {
  Matrix gram;                ///< WᵀW, p × p, both triangles filled
  Vector rhs;                 ///< Wᵀt, p entries
  double target_squares = 0;  ///< tᵀt
  Index rows = 0;             ///< rows of W (for the residual variance)

  /// p, the number of unknowns.
  Index parameters() const { return rhs.size(); }
  /// The problem on a subset of the unknowns (the others fixed at 0): rows
  /// and columns `columns` of WᵀW, entries of Wᵀt. Throws `InvalidArgument`
  /// for an index outside 0 … p−1. O(|columns|²).
  LeastSquaresProblem restricted(const std::vector<Index>& columns) const;
  /// ½‖Wx − t‖²·2 = xᵀWᵀWx − 2xᵀWᵀt + tᵀt, the residual sum of squares of
  /// `x` (clamped at 0 against rounding). O(p²).
  double residual_sum_of_squares(const VectorCRef& x) const;
  /// Throws `InvalidArgument` unless the sizes agree, every entry is finite
  /// and rows ≥ 0.
  void validate() const;
};

/// Σ over samples of Y_jᵀY_j, Y_jᵀτ_j and τ_j² for each joint j, where Y_j
/// (1 × p per sample) is joint j's row of the regressor.
class NormalEquations {
 public:
  /// Empty sums for `dof` joints (≥ 1) and `parameters` columns (≥ 1);
  /// throws `InvalidArgument` otherwise.
  NormalEquations(int dof, Index parameters);

  /// Adds m samples: `regressor` is (m·N) × p with sample s's joint j in row
  /// s·N + j (the regressors of the samples stacked), `tau` is m × N. Throws
  /// `InvalidArgument` on a size mismatch or a non-finite entry. O(m·N·p²);
  /// memory O(m·p) for one joint's block at a time.
  void add(const MatrixCRef& regressor, const MatrixCRef& tau);

  /// Adds the sums of `other` (same dof and p; `InvalidArgument` otherwise). O(N·p²).
  void add(const NormalEquations& other);

  /// N.
  int dof() const { return dof_; }
  /// p.
  Index parameters() const { return rhs_.rows(); }
  /// Samples added so far.
  Index samples() const { return samples_; }
  /// Y_jᵀY_j (p × p, symmetric) of joint j (0-based).
  const Matrix& gram(int joint) const { return gram_[static_cast<std::size_t>(joint)]; }
  /// Y_jᵀτ_j, column j of the p × N matrix.
  const Matrix& rhs() const { return rhs_; }
  /// τ_jᵀτ_j per joint (N entries).
  const Vector& target_squares() const { return target_squares_; }

  /// The stacked problem with joint j's equations multiplied by weights(j):
  /// WᵀW = Σ_j w_j² Y_jᵀY_j, Wᵀt = Σ_j w_j² Y_jᵀτ_j, rows = N·samples
  /// (summed in joint order). An empty `weights` means all 1; otherwise N
  /// finite values > 0 (`InvalidArgument`). O(N·p²).
  LeastSquaresProblem stacked(const VectorCRef& weights = Vector()) const;

 private:
  int dof_;
  std::vector<Matrix> gram_;
  Matrix rhs_;
  Vector target_squares_;
  Index samples_ = 0;
};

}  // namespace dynkern
