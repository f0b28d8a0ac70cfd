#include "core/symmetric_eigen.hpp"

#include <Eigen/Eigenvalues>

namespace dynkern::detail {

template <class M>
SymmetricEigen<M> symmetric_eigen(const std::type_identity_t<M>& a, bool vectors) {
  const Eigen::SelfAdjointEigenSolver<M> eig(a, vectors ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
  SymmetricEigen<M> out;
  out.converged = eig.info() == Eigen::Success;
  out.values = eig.eigenvalues();
  if (vectors) out.vectors = eig.eigenvectors();
  return out;
}

template SymmetricEigen<Eigen::MatrixXd> symmetric_eigen<Eigen::MatrixXd>(const Eigen::MatrixXd&, bool);
template SymmetricEigen<Eigen::Matrix4d> symmetric_eigen<Eigen::Matrix4d>(const Eigen::Matrix4d&, bool);
template SymmetricEigen<Eigen::Matrix3d> symmetric_eigen<Eigen::Matrix3d>(const Eigen::Matrix3d&, bool);

}  // namespace dynkern::detail
