#pragma once
/// \file
/// Common Eigen aliases used across the public API.

#include <Eigen/Core>

namespace dynkern {

using Index = Eigen::Index;
/// Column-major dense matrix of doubles (samples are rows unless stated).
using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;
/// Read-only view accepted at compiled boundaries (any column-major block).
using MatrixCRef = Eigen::Ref<const Matrix>;
using VectorCRef = Eigen::Ref<const Vector>;
/// Writable view.
using MatrixRef = Eigen::Ref<Matrix>;
/// Row-major dense matrix of doubles (C order: numpy's default layout).
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Read-only view of any row-major block (unit column stride, any row stride).
using RowMatrixCRef = Eigen::Ref<const RowMatrix>;

}  // namespace dynkern
