#include "dynkern/kernels/pol.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "dynkern/core/error.hpp"
#include "kernels/features.hpp"

namespace dynkern {

namespace {
void check_sigma(double sigma, const char* name) {
  if (!(sigma > 0.0) || !std::isfinite(sigma)) throw_invalid(name, "a finite value > 0", format_value(sigma));
}
}  // namespace

PolKernel::PolKernel(int dof, double sigma, JointSelection joints) : joints_(std::move(joints)), sigma_(sigma) {
  if (dof < 1) throw_invalid("dof", ">= 1", std::to_string(dof));
  if (joints_.dof() != dof) throw_invalid("joint selection dof", std::to_string(dof), std::to_string(joints_.dof()));
  check_sigma(sigma, "sigma");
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
  const int N = dof();
  const int na = joints_.active_count();
  const double inv_n = 1.0 / N;
  const double inv_1ps = 1.0 / (1.0 + sigma_);
  // (σ/(1+σ))^{N_a}: the all-σ term of the product, removed from k_σ − 1 (eq. 21).
  const double constant = std::pow(sigma_ * inv_1ps, na);
  const auto& A = a.features;
  const auto& B = b.features;
  double prod[detail::kKernelChunk];
  double vel[detail::kKernelChunk];
  double acc[detail::kKernelChunk];
  for (Index j = j0; j < j1; ++j) {
    double* col = out + (j - j0) * ld;
    for (Index c0 = i0; c0 < i1; c0 += detail::kKernelChunk) {
      const Index len = std::min(detail::kKernelChunk, i1 - c0);
      for (Index i = 0; i < len; ++i) prod[i] = 1.0;
      for (int q = 0; q < na; ++q) {
        const double cj = B(j, q) * inv_1ps;
        const double sj = B(j, na + q) * inv_1ps;
        const double s = sigma_ * inv_1ps;
        const double* ca = A.col(q).data() + c0;
        const double* sa = A.col(na + q).data() + c0;
        // (cos Δ + σ)/(1 + σ) with cos Δ = cos q_x cos q_y + sin q_x sin q_y.
        for (Index i = 0; i < len; ++i) prod[i] *= cj * ca[i] + sj * sa[i] + s;
      }
      for (Index i = 0; i < len; ++i) vel[i] = acc[i] = 0.0;
      for (int k = 0; k < N; ++k) {
        const double vj = B(j, 2 * na + k);
        const double wj = B(j, 2 * na + N + k);
        const double* va = A.col(2 * na + k).data() + c0;
        const double* wa = A.col(2 * na + N + k).data() + c0;
        for (Index i = 0; i < len; ++i) {
          vel[i] += vj * va[i];
          acc[i] += wj * wa[i];
        }
      }
      double* o = col + (c0 - i0);
      for (Index i = 0; i < len; ++i) {
        const double ks_minus_1 = prod[i] - constant;  // k_σ − 1, without cancellation through +1 − 1
        const double ks = ks_minus_1 + 1.0;
        const double v = vel[i] * inv_n;
        o[i] = (acc[i] * inv_n + v * v) * ks * ks + ks_minus_1;
      }
    }
  }
}

double PolKernel::diagonal(const PointSet& a, Index i) const {
  const int N = dof();
  const int na = joints_.active_count();
  const double constant = std::pow(sigma_ / (1.0 + sigma_), na);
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

double PolKernel::flops_per_entry() const { return 5.0 * joints_.active_count() + 4.0 * dof() + 8.0; }

}  // namespace dynkern
