#include "kernels/features.hpp"

#include <cmath>

namespace dynkern::detail {

namespace {
void resize_features(PointSet& out, Index n, Index d) {
  if (out.features.rows() != n || out.features.cols() != d) out.features.resize(n, d);
}
}  // namespace

void trig_features(const MatrixCRef& X, const JointSelection& joints, PointSet& out) {
  const int N = joints.dof();
  const int na = joints.active_count();
  const Index n = X.rows();
  resize_features(out, n, 2 * na + 2 * N);
  for (int a = 0; a < na; ++a) {
    const Index q = joints.active()[static_cast<std::size_t>(a)];
    for (Index i = 0; i < n; ++i) {
      out.features(i, a) = std::cos(X(i, q));
      out.features(i, na + a) = std::sin(X(i, q));
    }
  }
  out.features.middleCols(2 * na, 2 * N) = X.rightCols(2 * N);
}

void raw_features(const MatrixCRef& X, const JointSelection& joints, PointSet& out) {
  const int N = joints.dof();
  const int na = joints.active_count();
  resize_features(out, X.rows(), na + 2 * N);
  for (int a = 0; a < na; ++a) out.features.col(a) = X.col(joints.active()[static_cast<std::size_t>(a)]);
  out.features.middleCols(na, 2 * N) = X.rightCols(2 * N);
}

void exp_scaled(const double* d2, double scale, Index len, double* out) {
  Eigen::Map<Eigen::ArrayXd>(out, len) = (Eigen::Map<const Eigen::ArrayXd>(d2, len) * (-scale)).exp();
}

void squared_distances(const PointSet& a, Index i0, Index len, const PointSet& b, Index j, Index f0, Index d,
                       double* d2) {
  for (Index i = 0; i < len; ++i) d2[i] = 0.0;
  for (Index f = f0; f < f0 + d; ++f) {
    const double* col = a.features.col(f).data() + i0;
    const double bj = b.features(j, f);
    for (Index i = 0; i < len; ++i) {
      const double t = col[i] - bj;
      d2[i] += t * t;
    }
  }
}

}  // namespace dynkern::detail
