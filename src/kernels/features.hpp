#pragma once
// Private helpers shared by the kernels' prepare steps and tiles.

#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/kernels/point_set.hpp"

namespace dynkern::detail {

/// Longest run of samples a kernel processes with stack buffers.
inline constexpr Index kKernelChunk = 256;

inline void check_inputs(const MatrixCRef& X, int dof, const char* who) {
  if (X.cols() != 3 * dof) {
    throw_invalid(std::string(who) + " input columns", "3N = " + std::to_string(3 * dof),
                  std::to_string(X.cols()));
  }
}

/// out.features = [cos q_a, sin q_a, q̇, q̈] for the active joints a.
void trig_features(const MatrixCRef& X, const JointSelection& joints, PointSet& out);
/// out.features = [q_a, q̇, q̈].
void raw_features(const MatrixCRef& X, const JointSelection& joints, PointSet& out);

/// out[i] = exp(−d2[i]·scale) for i < len (vectorised).
void exp_scaled(const double* d2, double scale, Index len, double* out);

/// d2[i] = Σ_{f<d} (A(i0 + i, f0 + f) − B(j, f0 + f))², i < len.
void squared_distances(const PointSet& a, Index i0, Index len, const PointSet& b, Index j, Index f0, Index d,
                       double* d2);

}  // namespace dynkern::detail
