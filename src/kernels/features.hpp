#pragma once
// Private helpers shared by the kernels' prepare steps.

#include "dynkern/core/error.hpp"
#include "dynkern/kernels/point_set.hpp"

namespace dynkern::detail {

/// pol and mkl: below this, (1+σ)^{N_a} is far from overflow and the
/// product is scaled once.
inline constexpr double kMinInvPow = 1e-250;

/// Throws `InvalidArgument` unless X has 3·dof columns and only finite
/// entries (a NaN sample would otherwise poison a whole row and column of
/// every kernel matrix and, through the solve, the whole model).
void check_inputs(const MatrixCRef& X, int dof, const char* who);
/// The same for general inputs of width d (SPEC §9).
void check_general_inputs(const MatrixCRef& X, Index inputs, const char* who);

/// Throws `InvalidArgument` unless σ is finite and > 0.
void check_sigma(double sigma, const char* name);

/// Throws `InvalidArgument` unless dof ≥ 1 and the selection is for dof joints.
void check_dof(int dof, const JointSelection& joints);

/// out.features = [cos q_a, sin q_a, q̇, q̈] for the used joints a (n × (2N_a + 2N)).
void trig_features(const MatrixCRef& X, const JointSelection& joints, PointSet& out);
/// out.features = [q_a, q̇, q̈] (n × (N_a + 2N)).
void raw_features(const MatrixCRef& X, const JointSelection& joints, PointSet& out);

}  // namespace dynkern::detail
