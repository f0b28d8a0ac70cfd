#pragma once
// A two-link planar arm in closed form, the independent reference of the
// identification tests: joints about parallel z axes, link lengths a1, a2
// (DH: a_i, α = d = θ_i = 0), gravity g0 along −y of the base frame (in the
// plane of motion). Link i's parameters are taken in one of two frames, both
// turned by q1 + … + qi: at its distal end (DH frame i, `Frames::Distal`) or
// at its joint (the general chain's link frame, URDF's convention,
// `Frames::Proximal`).
//
// Euler–Lagrange by hand. With θ = q1 + q2, link i's frame at angle φ_i and
// origin o_i, a planar body's kinetic energy is
// ½m|ȯ|² + φ̇·ȯᵀS R(φ)h + ½J φ̇² (h = m·c, J = I_zz about the frame origin,
// S the 90° rotation), its potential g0·(m·o_y + (R(φ)h)_y). Summing both
// links, the dynamics depend on π only through six combinations,
//
//   A = I_zz1 + 2a1·h_x1 + a1²·m1 + a1²·m2     B = I_zz2 + 2a2·h_x2 + a2²·m2
//   C = a2·m2 + h_x2   D = h_y2   E = a1·m1 + h_x1 + a1·m2   F = h_y1
//
// in distal frames; in proximal frames (origins at the joints) the same with
// the distal offsets gone: A = I_zz1 + a1²·m2, B = I_zz2, C = h_x2, D = h_y2,
// E = h_x1 + a1·m2, F = h_y1. In both,
//
// T = ½A q̇1² + ½B θ̇² + a1(C cos q2 − D sin q2) q̇1 θ̇,
// V = g0 (E sin q1 + F cos q1 + C sin θ + D cos θ),
// and τ = Φ(q, q̇, q̈)·(A … F) with Φ from Lagrange's equations (below).
#include <Eigen/Dense>
#include <cmath>

#include "dynkern/core/random.hpp"
#include "dynkern/core/types.hpp"
#include "dynkern/identification/parameters.hpp"

namespace dynkern::testing {

struct PlanarArm {
  enum class Frames { Distal, Proximal };
  double a1 = 0.4, a2 = 0.3, g0 = 9.81;
  Frames frames = Frames::Distal;

  static constexpr int kDof = 2;
  static constexpr Index kParameters = 26;  // 13·N

  // The 6 × 26 matrix of the combinations A … F above (rows) in the standard
  // layout [m, hx, hy, hz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz] per link.
  Matrix combinations() const {
    Matrix c = Matrix::Zero(6, kParameters);
    const Index m1 = 0, hx1 = 1, hy1 = 2, izz1 = 9, m2 = 10, hx2 = 11, hy2 = 12, izz2 = 19;
    if (frames == Frames::Proximal) {
      c(0, izz1) = 1, c(0, m2) = a1 * a1;
      c(1, izz2) = 1;
      c(2, hx2) = 1;
      c(3, hy2) = 1;
      c(4, hx1) = 1, c(4, m2) = a1;
      c(5, hy1) = 1;
      return c;
    }
    c(0, izz1) = 1, c(0, hx1) = 2 * a1, c(0, m1) = a1 * a1, c(0, m2) = a1 * a1;
    c(1, izz2) = 1, c(1, hx2) = 2 * a2, c(1, m2) = a2 * a2;
    c(2, m2) = a2, c(2, hx2) = 1;
    c(3, hy2) = 1;
    c(4, m1) = a1, c(4, hx1) = 1, c(4, m2) = a1;
    c(5, hy1) = 1;
    return c;
  }

  // Φ (2 × 6): the torques of unit A … F.
  Matrix phi(const double* q, const double* qd, const double* qdd) const {
    const double c1 = std::cos(q[0]), s1 = std::sin(q[0]), c2 = std::cos(q[1]), s2 = std::sin(q[1]);
    const double ct = std::cos(q[0] + q[1]), st = std::sin(q[0] + q[1]);
    const double tdd = qdd[0] + qdd[1];
    const double v1 = qd[1] * (2 * qd[0] + qd[1]), v2 = qd[0] * qd[0], a1q = 2 * qdd[0] + qdd[1];
    Matrix f(2, 6);
    // κ(q2) = a1(C cos q2 − D sin q2), κ' its derivative:
    // τ1 = A q̈1 + B θ̈ + κ(2q̈1 + q̈2) + κ' q̇2(2q̇1 + q̇2) + g0(E c1 − F s1 + C cθ − D sθ)
    // τ2 = B θ̈ + κ q̈1 − κ' q̇1² + g0(C cθ − D sθ)
    f(0, 0) = qdd[0], f(1, 0) = 0;
    f(0, 1) = tdd, f(1, 1) = tdd;
    f(0, 2) = a1 * c2 * a1q - a1 * s2 * v1 + g0 * ct, f(1, 2) = a1 * c2 * qdd[0] + a1 * s2 * v2 + g0 * ct;
    f(0, 3) = -a1 * s2 * a1q - a1 * c2 * v1 - g0 * st, f(1, 3) = -a1 * s2 * qdd[0] + a1 * c2 * v2 - g0 * st;
    f(0, 4) = g0 * c1, f(1, 4) = 0;
    f(0, 5) = -g0 * s1, f(1, 5) = 0;
    return f;
  }

  // The regressor Y (2 × 26): Φ·combinations() plus the friction columns
  // q̇_j, sign(q̇_j), 1 at 20 + 3j + {0, 1, 2}.
  Matrix regressor(const double* q, const double* qd, const double* qdd) const {
    Matrix y = Matrix::Zero(kDof, kParameters);
    y.leftCols(20) = phi(q, qd, qdd) * combinations().leftCols(20);
    for (int j = 0; j < kDof; ++j) {
      y(j, 20 + 3 * j) = qd[j];
      y(j, 20 + 3 * j + 1) = qd[j] > 0 ? 1.0 : (qd[j] < 0 ? -1.0 : 0.0);
      y(j, 20 + 3 * j + 2) = 1.0;
    }
    return y;
  }

  // The regressor stacked over n states (rows s·N + j), states in `x` (n × 6).
  Matrix stacked(const Matrix& x) const {
    Matrix y(kDof * x.rows(), kParameters);
    for (Index s = 0; s < x.rows(); ++s) {
      const Eigen::RowVectorXd row = x.row(s);
      y.middleRows(kDof * s, kDof) = regressor(row.data(), row.data() + 2, row.data() + 4);
    }
    return y;
  }
};

// Uniform states q ∈ [−π, π], q̇ ∈ ±2, q̈ ∈ ±4 (n × 3N).
inline Matrix planar_states(Index n, std::uint64_t seed) {
  Rng rng(seed);
  Matrix x(n, 6);
  for (Index s = 0; s < n; ++s) {
    for (int j = 0; j < 2; ++j) {
      x(s, j) = rng.uniform(-M_PI, M_PI);
      x(s, 2 + j) = rng.uniform(-2.0, 2.0);
      x(s, 4 + j) = rng.uniform(-4.0, 4.0);
    }
  }
  return x;
}

// A random rigid body's 10 standard parameters about its frame origin: mass
// in [0.5, 3] kg, centre of mass in a ±0.2 m box, centroidal second moment
// R·diag(σ)·Rᵀ with σ in [1e-3, 2e-2] kg·m² (so J ≻ 0), by the
// parallel-axis theorem from the centroid.
inline Vector random_link(Rng& rng) {
  const double m = rng.uniform(0.5, 3.0);
  const Eigen::Vector3d c(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
  Eigen::Matrix3d a;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) a(r, k) = rng.uniform(-1.0, 1.0);
  }
  const Eigen::Matrix3d rot = Eigen::HouseholderQR<Eigen::Matrix3d>(a).householderQ();
  const Eigen::Vector3d sigma(rng.uniform(1e-3, 2e-2), rng.uniform(1e-3, 2e-2), rng.uniform(1e-3, 2e-2));
  const Eigen::Matrix3d second = rot * sigma.asDiagonal() * rot.transpose() + m * c * c.transpose();
  const Eigen::Matrix3d inertia = second.trace() * Eigen::Matrix3d::Identity() - second;
  Vector p(10);
  p << m, m * c.x(), m * c.y(), m * c.z(), inertia(0, 0), inertia(0, 1), inertia(0, 2), inertia(1, 1), inertia(1, 2),
      inertia(2, 2);
  return p;
}

// A consistent planar robot: two random links, viscous and Coulomb friction
// in [0.1, 1], offsets in ±0.5.
inline Vector random_planar_parameters(std::uint64_t seed) {
  Rng rng(seed);
  Vector pi(PlanarArm::kParameters);
  pi.segment(0, 10) = random_link(rng);
  pi.segment(10, 10) = random_link(rng);
  for (int j = 0; j < 2; ++j) {
    pi(20 + 3 * j) = rng.uniform(0.1, 1.0);
    pi(20 + 3 * j + 1) = rng.uniform(0.1, 1.0);
    pi(20 + 3 * j + 2) = rng.uniform(-0.5, 0.5);
  }
  return pi;
}

// Torques (n × N) of parameters π on states x, plus N(0, noise²) noise.
inline Matrix planar_torques(const PlanarArm& arm, const Matrix& x, const Vector& pi, double noise = 0.0,
                             std::uint64_t seed = 1) {
  const Matrix y = arm.stacked(x);
  const Vector t = y * pi;
  Rng rng(seed, 99);
  Matrix tau(x.rows(), 2);
  for (Index s = 0; s < x.rows(); ++s) {
    for (int j = 0; j < 2; ++j) tau(s, j) = t(2 * s + j) + (noise > 0 ? noise * rng.normal() : 0.0);
  }
  return tau;
}

}  // namespace dynkern::testing
