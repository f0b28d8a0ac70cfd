#include "dynkern/kernels/mkl.hpp"

#include <algorithm>
#include <cmath>

#include "dynkern/core/error.hpp"
#include "kernels/features.hpp"

namespace dynkern {

namespace {
RbfsKernel make_rbfs(int dof, double sigma_rbfs, const JointSelection& joints) {
  if (!(sigma_rbfs > 0.0) || !std::isfinite(sigma_rbfs)) {
    throw_invalid("sigma_rbfs", "a finite value > 0", format_value(sigma_rbfs));
  }
  return RbfsKernel(dof, sigma_rbfs, joints);
}
}  // namespace

MklKernel::MklKernel(int dof, double sigma_pol, double sigma_rbfs, double delta, JointSelection joints,
                     double trace_scale)
    : pol_(dof, sigma_pol, joints), rbfs_(make_rbfs(dof, sigma_rbfs, joints)), delta_(delta), trace_scale_(trace_scale) {
  if (!(delta >= 0.0 && delta <= 1.0)) throw_invalid("delta", "a value in [0, 1]", format_value(delta));
  if (!(trace_scale > 0.0) || !std::isfinite(trace_scale)) {
    throw_invalid("trace_scale", "a finite value > 0", format_value(trace_scale));
  }
}

double MklKernel::trace_scale_of(const PointSet& train) const {
  if (train.size() == 0) throw_invalid("training set size", ">= 1 sample", "0");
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
  const double wp = delta_ * trace_scale_;
  const double wr = 1.0 - delta_;
  double r[detail::kKernelChunk];
  for (Index j = j0; j < j1; ++j) {
    double* col = out + (j - j0) * ld;
    pol_.tile(a, i0, i1, b, j, j + 1, col, ld);
    for (Index c0 = i0; c0 < i1; c0 += detail::kKernelChunk) {
      const Index len = std::min(detail::kKernelChunk, i1 - c0);
      rbfs_.tile(a, c0, c0 + len, b, j, j + 1, r, len);
      double* o = col + (c0 - i0);
      for (Index i = 0; i < len; ++i) o[i] = wp * o[i] + wr * r[i];
    }
  }
}

double MklKernel::diagonal(const PointSet& a, Index i) const {
  return delta_ * trace_scale_ * pol_.diagonal(a, i) + (1.0 - delta_);
}

double MklKernel::flops_per_entry() const { return pol_.flops_per_entry() + rbfs_.flops_per_entry() + 3.0; }

}  // namespace dynkern
