#include "kernels/features.hpp"

#include <cmath>
#include <string>

namespace dynkern::detail {

namespace {
void resize_features(PointSet& out, Index n, Index d) {
  if (out.features.rows() != n || out.features.cols() != d) out.features.resize(n, d);
}

void check_finite(const MatrixCRef& X, const char* who) {
  if (!X.allFinite()) {
    for (Index c = 0; c < X.cols(); ++c) {
      for (Index r = 0; r < X.rows(); ++r) {
        if (!std::isfinite(X(r, c))) {
          throw_invalid(std::string(who) + " input (row " + std::to_string(r) + ", column " + std::to_string(c) + ")",
                        "a finite value", format_value(X(r, c)));
        }
      }
    }
  }
}

}  // namespace

void check_inputs(const MatrixCRef& X, int dof, const char* who) {
  if (X.cols() != 3 * dof) {
    throw_invalid(std::string(who) + " input columns", "3N = " + std::to_string(3 * dof),
                  std::to_string(X.cols()));
  }
  check_finite(X, who);
}

void check_general_inputs(const MatrixCRef& X, Index inputs, const char* who) {
  if (X.cols() != inputs) {
    throw_invalid(std::string(who) + " input columns", std::to_string(inputs), std::to_string(X.cols()));
  }
  check_finite(X, who);
}

void check_sigma(double sigma, const char* name) {
  if (!(sigma > 0.0) || !std::isfinite(sigma)) throw_invalid(name, "a finite value > 0", format_value(sigma));
}

void check_dof(int dof, const JointSelection& joints) {
  if (dof < 1) throw_invalid("dof", ">= 1", std::to_string(dof));
  if (joints.dof() != dof) {
    throw_invalid("joint selection dof", std::to_string(dof), std::to_string(joints.dof()));
  }
}

void trig_features(const MatrixCRef& X, const JointSelection& joints, PointSet& out) {
  const int N = joints.dof();
  const int na = joints.active_count();
  const Index n = X.rows();
  resize_features(out, n, 2 * na + 2 * N);
  for (int a = 0; a < na; ++a) {
    const Index q = joints.active()[static_cast<std::size_t>(a)];
    double* c = out.features.col(a).data();
    double* s = out.features.col(na + a).data();
    const double* x = X.col(q).data();
    for (Index i = 0; i < n; ++i) {
      c[i] = std::cos(x[i]);
      s[i] = std::sin(x[i]);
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

}  // namespace dynkern::detail
