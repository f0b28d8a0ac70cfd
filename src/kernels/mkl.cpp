#include "dynkern/kernels/mkl.hpp"

#include <cmath>

#include "dynkern/core/error.hpp"
#include "kernels/features.hpp"
#include "kernels/gaussian.hpp"
#include "kernels/simd.hpp"

namespace dynkern {

namespace {
using detail::Vec;

PolKernel make_pol(int dof, double sigma_pol, const JointSelection& joints) {
  detail::check_sigma(sigma_pol, "sigma_pol");
  return PolKernel(dof, sigma_pol, joints);
}
RbfsKernel make_rbfs(int dof, double sigma_rbfs, const JointSelection& joints) {
  detail::check_sigma(sigma_rbfs, "sigma_rbfs");
  return RbfsKernel(dof, sigma_rbfs, joints);
}

// δ·s·k_pol + (1 − δ)·k_rbfs in one pass over the shared features
// [cos q_a, sin q_a, q̇, q̈]: each feature vector is loaded once for both
// parts. The pol part is PolBody's arithmetic, the rbfs distance is by
// differences (see gaussian.hpp); both symmetric in x and y.
template <bool kScaleEach>
struct MklBody {
  Index na;
  Index dof;
  double sigma;
  double inv_1ps;
  double inv_pow;
  double constant;
  double inv_n;
  double neg_scale;  // −1/(2σ_rbfs)
  double w_pol;      // δ·s
  double w_rbfs;     // 1 − δ

  template <int P, int C>
  void eval(const double* p, Index ps, const double* b, Index ldb, Vec* r) const {
    constexpr int M = P * C;
    Vec prod[M];
    Vec vel[M];
    Vec acc[M];
    Vec d2[M];  // the angle part of the rbfs distance
    Vec e2[M];  // its velocity and acceleration part (a second FMA chain)
    for (int k = 0; k < M; ++k) {
      prod[k] = Vec(1.0);
      vel[k] = Vec(0.0);
      acc[k] = Vec(0.0);
      d2[k] = Vec(0.0);
      e2[k] = Vec(0.0);
    }
    const Vec s(sigma);
    for (Index q = 0; q < na; ++q) {
      const double* cb = b + q * ldb;
      const double* sb = b + (na + q) * ldb;
      for (int pp = 0; pp < P; ++pp) {
        const Vec ca = detail::load(p + q * ps + pp * detail::kLanes);
        const Vec sa = detail::load(p + (na + q) * ps + pp * detail::kLanes);
        for (int c = 0; c < C; ++c) {
          const int k = pp * C + c;
          const Vec cbv(cb[c]);
          const Vec sbv(sb[c]);
          const Vec g = xsimd::fma(ca, cbv, xsimd::fma(sa, sbv, s));
          if constexpr (kScaleEach) {
            prod[k] = prod[k] * (g * Vec(inv_1ps));
          } else {
            prod[k] = prod[k] * g;
          }
          const Vec tc = ca - cbv;
          const Vec ts = sa - sbv;
          d2[k] = xsimd::fma(tc, tc, d2[k]);
          d2[k] = xsimd::fma(ts, ts, d2[k]);
        }
      }
    }
    for (Index f = 2 * na; f < 2 * na + dof; ++f) {
      const double* vb = b + f * ldb;
      const double* wb = b + (f + dof) * ldb;
      for (int pp = 0; pp < P; ++pp) {
        const Vec va = detail::load(p + f * ps + pp * detail::kLanes);
        const Vec wa = detail::load(p + (f + dof) * ps + pp * detail::kLanes);
        for (int c = 0; c < C; ++c) {
          const int k = pp * C + c;
          const Vec vbv(vb[c]);
          const Vec wbv(wb[c]);
          vel[k] = xsimd::fma(va, vbv, vel[k]);
          acc[k] = xsimd::fma(wa, wbv, acc[k]);
          const Vec tv = va - vbv;
          const Vec tw = wa - wbv;
          e2[k] = xsimd::fma(tv, tv, e2[k]);
          e2[k] = xsimd::fma(tw, tw, e2[k]);
        }
      }
    }
    for (int k = 0; k < M; ++k) {
      const Vec ks1 = xsimd::fma(prod[k], Vec(inv_pow), Vec(-constant));
      const Vec ks = ks1 + Vec(1.0);
      const Vec v = vel[k] * Vec(inv_n);
      const Vec w = xsimd::fma(acc[k], Vec(inv_n), v * v);
      const Vec kpol = xsimd::fma(w, ks * ks, ks1);
      const Vec krbfs = detail::exp_nonpositive((d2[k] + e2[k]) * Vec(neg_scale));
      r[k] = xsimd::fma(Vec(w_pol), kpol, Vec(w_rbfs) * krbfs);
    }
  }
};

}  // namespace

MklKernel::MklKernel(int dof, double sigma_pol, double sigma_rbfs, double delta, JointSelection joints,
                     double trace_scale)
    : pol_(make_pol(dof, sigma_pol, joints)),
      rbfs_(make_rbfs(dof, sigma_rbfs, joints)),
      delta_(delta),
      trace_scale_(trace_scale) {
  if (!(delta >= 0.0 && delta <= 1.0)) throw_invalid("delta", "a value in [0, 1]", format_value(delta));
  if (!(trace_scale > 0.0) || !std::isfinite(trace_scale)) {
    throw_invalid("trace_scale", "a finite value > 0", format_value(trace_scale));
  }
}

double MklKernel::trace_scale_of(const PointSet& train) const {
  if (train.size() == 0) throw_invalid("training set size", ">= 1 sample", "0");
  if (train.features.cols() != feature_count()) {
    throw_invalid("mkl training features", std::to_string(feature_count()) + " columns",
                  std::to_string(train.features.cols()));
  }
  double trace = 0.0;
  for (Index i = 0; i < train.size(); ++i) trace += pol_.diagonal(train, i);
  return static_cast<double>(train.size()) / trace;
}

MklKernel MklKernel::with_trace_scale_of(const PointSet& train) const {
  MklKernel k = *this;
  k.trace_scale_ = trace_scale_of(train);
  return k;
}

void MklKernel::tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
                     Index ld) const {
  const int na = joints().active_count();
  const double sigma = pol_.sigma();
  const double inv_1ps = 1.0 / (1.0 + sigma);
  const double inv_pow = pol_.inv_pow_;
  const double constant = pol_.constant_;
  const double neg_scale = -0.5 / rbfs_.sigma();
  const double w_pol = delta_ * trace_scale_;
  const double w_rbfs = 1.0 - delta_;
  if (inv_pow >= detail::kMinInvPow) {
    const MklBody<false> body{na, dof(), sigma, inv_1ps, inv_pow, constant, 1.0 / dof(), neg_scale, w_pol, w_rbfs};
    detail::run_tile(a, i0, i1, b, j0, j1, out, ld, body);
  } else {
    const MklBody<true> body{na, dof(), sigma, inv_1ps, 1.0, constant, 1.0 / dof(), neg_scale, w_pol, w_rbfs};
    detail::run_tile(a, i0, i1, b, j0, j1, out, ld, body);
  }
}

double MklKernel::diagonal(const PointSet& a, Index i) const {
  return delta_ * trace_scale_ * pol_.diagonal(a, i) + (1.0 - delta_);
}

// pol's flops, the rbfs distance (3 per feature), exp, and the combination (3).
double MklKernel::flops_per_entry() const {
  return pol_.flops_per_entry() + detail::gaussian_flops(feature_count()) + 3.0;
}

}  // namespace dynkern
