#pragma once
// Shared test data: reproducible inputs without any library RNG (a fixed LCG),
// smooth torque-like targets, a deterministic CSV-sized data set, and the
// kernels straight from SPEC §2 with a naive Gram builder.
#include <Eigen/Dense>
#include <cmath>

#include "dynkern/core/types.hpp"
#include "dynkern/io/csv.hpp"

namespace dynkern::testing {

struct Lcg {
  unsigned long long s;
  double uniform(double lo, double hi) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(s >> 11) * 0x1.0p-53;
  }
};

inline Matrix random_inputs(Index n, int dof, unsigned long long seed, double qd = 2.0, double qdd = 4.0) {
  Lcg g{seed};
  Matrix X(n, 3 * dof);
  for (Index i = 0; i < n; ++i) {
    for (int j = 0; j < dof; ++j) {
      X(i, j) = g.uniform(-M_PI, M_PI);
      X(i, dof + j) = g.uniform(-qd, qd);
      X(i, 2 * dof + j) = g.uniform(-qdd, qdd);
    }
  }
  return X;
}

/// A smooth torque-like target per joint.
inline Matrix smooth_targets(const Matrix& X, int dof) {
  Matrix Y(X.rows(), dof);
  for (Index i = 0; i < X.rows(); ++i) {
    for (int j = 0; j < dof; ++j) {
      Y(i, j) = std::sin(X(i, j)) * X(i, 2 * dof + j) * 0.3 + std::cos(X(i, (j + 1) % dof)) * X(i, dof + j) +
                0.1 * X(i, dof + j) * X(i, dof + (j + 1) % dof);
    }
  }
  return Y;
}

/// A random n-sample data set of an N-joint robot: `random_inputs` states and
/// the smooth target tau_j = sin(q_j) * qdd_j + qd_j.
inline Dataset random_dataset(Index n, int N, unsigned long long seed, double qd = 2.0, double qdd = 4.0) {
  Dataset d;
  d.dof = N;
  d.X = random_inputs(n, N, seed, qd, qdd);
  d.tau = (d.X.leftCols(N).array().sin() * d.X.rightCols(N).array() + d.X.middleCols(N, N).array()).matrix();
  return d;
}

/// A deterministic, smooth n-sample data set of an N-joint robot (no RNG):
/// inputs are phase-shifted sines, tau_j = cos(q_j) * qdd_j.
inline Dataset wave_dataset(Index n, int N, double phase) {
  Dataset d;
  d.dof = N;
  d.X.resize(n, 3 * N);
  for (Index i = 0; i < n; ++i) {
    for (int c = 0; c < 3 * N; ++c) d.X(i, c) = 2.5 * std::sin(phase + 0.61 * static_cast<double>(i) * (c + 1) + c);
  }
  d.tau = (d.X.leftCols(N).array().cos() * d.X.rightCols(N).array()).matrix();
  return d;
}

inline double naive_rbf(const Vector& x, const Vector& y, double sigma) {
  return std::exp(-(x - y).squaredNorm() / (2 * sigma));
}

inline Vector trig_phi(const Vector& x, int N) {
  Vector p(4 * N);
  for (int i = 0; i < N; ++i) {
    p[i] = std::cos(x[i]);
    p[N + i] = std::sin(x[i]);
  }
  p.segment(2 * N, 2 * N) = x.segment(N, 2 * N);
  return p;
}

inline double naive_rbfs(const Vector& x, const Vector& y, int N, double sigma) {
  return std::exp(-(trig_phi(x, N) - trig_phi(y, N)).squaredNorm() / (2 * sigma));
}

inline double naive_pol(const Vector& x, const Vector& y, int N, double sigma) {
  double prod = 1;
  for (int i = 0; i < N; ++i) prod *= (std::cos(x[i] - y[i]) + sigma) / (1 + sigma);
  const double ks = prod - std::pow(sigma / (1 + sigma), N) + 1;
  const double qd = x.segment(N, N).dot(y.segment(N, N)) / N;
  const double qdd = x.segment(2 * N, N).dot(y.segment(2 * N, N)) / N;
  return (qdd + qd * qd) * ks * ks + ks - 1;
}

template <class F>
Matrix naive_gram(const Matrix& A, const Matrix& B, F k) {
  Matrix K(A.rows(), B.rows());
  for (Index i = 0; i < A.rows(); ++i) {
    for (Index j = 0; j < B.rows(); ++j) K(i, j) = k(Vector(A.row(i).transpose()), Vector(B.row(j).transpose()));
  }
  return K;
}

}  // namespace dynkern::testing
