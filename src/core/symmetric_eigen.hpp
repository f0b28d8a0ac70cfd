#pragma once
// Eigen-decompositions of symmetric matrices (private), for the library and
// its tests: Eigen's SelfAdjointEigenSolver behind one compiled instance per
// matrix type (src/core/symmetric_eigen.cpp). The solver is the most
// expensive Eigen template this project instantiates, about 9 s of GCC for
// each translation unit that instantiates it, and the identification, the
// mean's covariance and the tests' references each did (docs/performance.md,
// "CI time"). The results are Eigen's own, bit for bit.

#include <Eigen/Core>
#include <type_traits>

namespace dynkern::detail {

/// The eigenvalues (ascending) and eigenvectors of a symmetric matrix M
/// (its lower triangle is read).
template <class M>
struct SymmetricEigen {
  Eigen::Matrix<double, M::RowsAtCompileTime, 1> values;
  M vectors;  ///< one eigenvector per column; unset when only the values were asked for
  bool converged = false;  ///< Eigen's info() == Success
};

/// Eigen::SelfAdjointEigenSolver<M>(a, vectors ? ComputeEigenvectors :
/// EigenvaluesOnly), for M = Eigen::MatrixXd, Matrix4d (pseudo-inertias) and
/// Matrix3d (inertia tensors); the type is named at the call:
/// symmetric_eigen<Eigen::Matrix4d>(a).
template <class M>
SymmetricEigen<M> symmetric_eigen(const std::type_identity_t<M>& a, bool vectors = true);

}  // namespace dynkern::detail
