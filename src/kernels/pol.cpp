#include "dynkern/kernels/pol.hpp"

#include <cmath>

#include "kernels/features.hpp"
#include "kernels/simd.hpp"

namespace dynkern {

namespace {
using detail::Vec;

// k_pol over one panel, feature layout [cos q_a, sin q_a, q̇, q̈].
//
// Per used joint the factor is g = cos q_x cos q_y + sin q_x sin q_y + σ
// (= cos Δ + σ, by the angle-difference identity); the product of the N_a
// factors is scaled by (1+σ)^{−N_a} once at the end. When (1+σ)^{N_a} would
// overflow, each factor is scaled instead (kScaleEach). Every step is
// symmetric in x and y (fma(a, b, c) = fma(b, a, c)), so k(x, y) and k(y, x)
// have the same bits.
template <bool kScaleEach>
struct PolBody {
  Index na;
  Index dof;
  double sigma;
  double inv_1ps;    // 1/(1+σ)
  double inv_pow;    // (1+σ)^{−N_a} (1 when kScaleEach)
  double constant;   // (σ/(1+σ))^{N_a}
  double inv_n;      // 1/N

  template <int P, int C>
  void eval(const double* p, Index ps, const double* b, Index ldb, Vec* r) const {
    constexpr int M = P * C;
    Vec prod[M];
    Vec vel[M];
    Vec acc[M];
    for (int k = 0; k < M; ++k) {
      prod[k] = Vec(1.0);
      vel[k] = Vec(0.0);
      acc[k] = Vec(0.0);
    }
    const Vec s(sigma);
    for (Index q = 0; q < na; ++q) {
      const double* cb = b + q * ldb;
      const double* sb = b + (na + q) * ldb;
      for (int pp = 0; pp < P; ++pp) {
        const Vec ca = detail::load(p + q * ps + pp * detail::kLanes);
        const Vec sa = detail::load(p + (na + q) * ps + pp * detail::kLanes);
        for (int c = 0; c < C; ++c) {
          const Vec g = xsimd::fma(ca, Vec(cb[c]), xsimd::fma(sa, Vec(sb[c]), s));
          Vec& pr = prod[pp * C + c];
          if constexpr (kScaleEach) {
            pr = pr * (g * Vec(inv_1ps));
          } else {
            pr = pr * g;
          }
        }
      }
    }
    // q̇ and q̈ products in one loop: two independent FMA chains per entry.
    detail::add_product_pairs<P, C>(p, ps, b, ldb, 2 * na, 2 * na + dof, dof, vel, acc);
    for (int k = 0; k < M; ++k) {
      // k_σ − 1 = Π(...) − (σ/(1+σ))^{N_a}, formed directly (eq. 21): no +1 − 1 cancellation.
      const Vec ks1 = xsimd::fma(prod[k], Vec(inv_pow), Vec(-constant));
      const Vec ks = ks1 + Vec(1.0);
      const Vec v = vel[k] * Vec(inv_n);
      const Vec w = xsimd::fma(acc[k], Vec(inv_n), v * v);
      r[k] = xsimd::fma(w, ks * ks, ks1);
    }
  }
};

}  // namespace

PolKernel::PolKernel(int dof, double sigma, JointSelection joints) : joints_(std::move(joints)), sigma_(sigma) {
  detail::check_dof(dof, joints_);
  detail::check_sigma(sigma, "sigma");
  inv_pow_ = std::pow(1.0 + sigma_, -joints_.active_count());
  constant_ = std::pow(sigma_ / (1.0 + sigma_), joints_.active_count());
}

PointSet PolKernel::prepare(const MatrixCRef& X) const {
  PointSet p;
  prepare_into(X, p);
  return p;
}

void PolKernel::prepare_into(const MatrixCRef& X, PointSet& out) const {
  detail::check_inputs(X, dof(), "pol");
  detail::trig_features(X, joints_, out);
}

void PolKernel::tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
                     Index ld) const {
  const int na = joints_.active_count();
  const double inv_1ps = 1.0 / (1.0 + sigma_);
  const double inv_pow = inv_pow_;
  const double constant = constant_;
  if (inv_pow >= detail::kMinInvPow) {
    const PolBody<false> body{na, dof(), sigma_, inv_1ps, inv_pow, constant, 1.0 / dof()};
    detail::run_tile(a, i0, i1, b, j0, j1, out, ld, body);
  } else {
    const PolBody<true> body{na, dof(), sigma_, inv_1ps, 1.0, constant, 1.0 / dof()};
    detail::run_tile(a, i0, i1, b, j0, j1, out, ld, body);
  }
}

double PolKernel::diagonal(const PointSet& a, Index i) const {
  const int N = dof();
  const int na = joints_.active_count();
  // cos 0 = 1: every factor is (1 + σ)/(1 + σ) = 1, so k_σ(x, x) = 2 − (σ/(1+σ))^{N_a}.
  const double constant = constant_;
  double vel = 0.0;
  double acc = 0.0;
  for (int k = 0; k < N; ++k) {
    vel += a.features(i, 2 * na + k) * a.features(i, 2 * na + k);
    acc += a.features(i, 2 * na + N + k) * a.features(i, 2 * na + N + k);
  }
  const double ks_minus_1 = 1.0 - constant;
  const double ks = ks_minus_1 + 1.0;
  const double v = vel / N;
  return (acc / N + v * v) * ks * ks + ks_minus_1;
}

Index PolKernel::feature_count() const { return 2 * joints_.active_count() + 2 * dof(); }

// Per entry: each used joint 2 FMA + 1 multiply (5 flops), each joint's q̇ and
// q̈ products 2 FMA (4 flops), the final combination 10 flops (FMA = 2 flops).
double PolKernel::flops_per_entry() const { return 5.0 * joints_.active_count() + 4.0 * dof() + 10.0; }

}  // namespace dynkern
