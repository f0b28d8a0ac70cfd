#pragma once
// Test-side references for the kernels: a fixed-seed generator of random
// robot states and naive scalar kernels written straight from SPEC §2 on the
// raw 3N-vectors x = (q, q̇, q̈). Nothing here calls dynkern's kernel code.

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "dynkern/kernels/kernel.hpp"

namespace dynkern::test {

/// splitmix64: a tiny fixed generator (std:: distributions are implementation-defined).
class TestRng {
 public:
  explicit TestRng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

/// n random states of an N-joint robot: q ∈ [−π, π], q̇ ∈ [−2, 2], q̈ ∈ [−4, 4].
inline Eigen::MatrixXd random_states(Eigen::Index n, int N, std::uint64_t seed) {
  TestRng rng(seed);
  Eigen::MatrixXd X(n, 3 * N);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int j = 0; j < N; ++j) {
      X(i, j) = rng.uniform(-M_PI, M_PI);
      X(i, N + j) = rng.uniform(-2.0, 2.0);
      X(i, 2 * N + j) = rng.uniform(-4.0, 4.0);
    }
  }
  return X;
}

/// true when joint j (0-based) is ignored; `ignored` holds 1-based joints.
inline bool is_ignored(const std::vector<int>& ignored, int j) {
  for (int k : ignored) {
    if (k == j + 1) return true;
  }
  return false;
}

/// SPEC §2: k_σ = Π_i (cos Δ_i + σ)/(1 + σ) − (σ/(1+σ))^{N_a} + 1 over used joints.
inline double naive_k_sigma(const Eigen::VectorXd& x, const Eigen::VectorXd& y, int N, double sigma,
                            const std::vector<int>& ignored) {
  double prod = 1.0;
  int na = 0;
  for (int i = 0; i < N; ++i) {
    if (is_ignored(ignored, i)) continue;
    prod *= (std::cos(x(i) - y(i)) + sigma) / (1.0 + sigma);
    ++na;
  }
  return prod - std::pow(sigma / (1.0 + sigma), na) + 1.0;
}

/// SPEC §2: k_pol = (⟨q̈_x, q̈_y⟩/N + (⟨q̇_x, q̇_y⟩/N)²)·k_σ² + k_σ − 1.
inline double naive_pol(const Eigen::VectorXd& x, const Eigen::VectorXd& y, int N, double sigma,
                        const std::vector<int>& ignored = {}) {
  const double ks = naive_k_sigma(x, y, N, sigma, ignored);
  double vel = 0.0;
  double acc = 0.0;
  for (int i = 0; i < N; ++i) {
    vel += x(N + i) * y(N + i);
    acc += x(2 * N + i) * y(2 * N + i);
  }
  return (acc / N + (vel / N) * (vel / N)) * ks * ks + ks - 1.0;
}

/// SPEC §2, eq. (25): exp(−‖x − y‖²/(2σ)), ignored joints' q left out.
inline double naive_rbf(const Eigen::VectorXd& x, const Eigen::VectorXd& y, int N, double sigma,
                        const std::vector<int>& ignored = {}) {
  double d2 = 0.0;
  for (int i = 0; i < 3 * N; ++i) {
    if (i < N && is_ignored(ignored, i)) continue;
    d2 += (x(i) - y(i)) * (x(i) - y(i));
  }
  return std::exp(-d2 / (2.0 * sigma));
}

/// SPEC §2, eq. (24): exp(−‖φ(x) − φ(y)‖²/(2σ)), φ = (cos q, sin q, q̇, q̈).
inline double naive_rbfs(const Eigen::VectorXd& x, const Eigen::VectorXd& y, int N, double sigma,
                         const std::vector<int>& ignored = {}) {
  double d2 = 0.0;
  for (int i = 0; i < N; ++i) {
    if (is_ignored(ignored, i)) continue;
    const double dc = std::cos(x(i)) - std::cos(y(i));
    const double ds = std::sin(x(i)) - std::sin(y(i));
    d2 += dc * dc + ds * ds;
  }
  for (int i = N; i < 3 * N; ++i) d2 += (x(i) - y(i)) * (x(i) - y(i));
  return std::exp(-d2 / (2.0 * sigma));
}

/// SPEC §2, eq. (28): δ·s·k_pol + (1 − δ)·k_rbfs.
inline double naive_mkl(const Eigen::VectorXd& x, const Eigen::VectorXd& y, int N, double sigma_pol,
                        double sigma_rbfs, double delta, double scale, const std::vector<int>& ignored = {}) {
  return delta * scale * naive_pol(x, y, N, sigma_pol, ignored) +
         (1.0 - delta) * naive_rbfs(x, y, N, sigma_rbfs, ignored);
}

/// The naive kernel described by a parameter record (only the record is
/// dynkern's; the arithmetic is the functions above).
inline double naive_kernel(const KernelParams& p, const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
  switch (p.type) {
    case KernelType::Pol: return naive_pol(x, y, p.dof, p.sigma, p.ignore_q);
    case KernelType::Rbf: return naive_rbf(x, y, p.dof, p.sigma, p.ignore_q);
    case KernelType::Rbfs: return naive_rbfs(x, y, p.dof, p.sigma, p.ignore_q);
    case KernelType::Mkl:
      return naive_mkl(x, y, p.dof, p.sigma, p.sigma_rbfs, p.delta, p.trace_scale, p.ignore_q);
  }
  return NAN;
}

/// Naive K(X, Y) by a double loop over naive_kernel.
inline Eigen::MatrixXd naive_gram(const KernelParams& p, const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y) {
  Eigen::MatrixXd K(X.rows(), Y.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    for (Eigen::Index j = 0; j < Y.rows(); ++j) K(i, j) = naive_kernel(p, X.row(i).transpose(), Y.row(j).transpose());
  }
  return K;
}

/// One kernel of each kind (mkl with a non-trivial trace scale), optionally
/// ignoring joint 1.
inline std::vector<KernelParams> all_kernel_params(int N, bool ignore_first = false) {
  std::vector<KernelParams> out;
  for (KernelType t : {KernelType::Pol, KernelType::Rbf, KernelType::Rbfs, KernelType::Mkl}) {
    KernelParams p;
    p.type = t;
    p.dof = N;
    p.sigma = t == KernelType::Pol || t == KernelType::Mkl ? 0.7 : 3.0;
    p.sigma_rbfs = 2.5;
    p.delta = 0.3;
    p.trace_scale = 0.45;
    if (ignore_first) p.ignore_q = {1};
    out.push_back(p);
  }
  return out;
}

}  // namespace dynkern::test
