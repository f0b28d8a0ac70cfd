#include "dynkern/kernels/rbf.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "dynkern/core/error.hpp"
#include "kernels/features.hpp"

namespace dynkern {

namespace {
void check(int dof, double sigma, const JointSelection& joints) {
  if (dof < 1) throw_invalid("dof", ">= 1", std::to_string(dof));
  if (joints.dof() != dof) throw_invalid("joint selection dof", std::to_string(dof), std::to_string(joints.dof()));
  if (!(sigma > 0.0) || !std::isfinite(sigma)) throw_invalid("sigma", "a finite value > 0", format_value(sigma));
}

// exp(−‖a_i − b_j‖²/(2σ)) over all features, column by column.
void gaussian_tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
                   Index ld, double sigma) {
  const Index d = a.features.cols();
  const double scale = 0.5 / sigma;
  double d2[detail::kKernelChunk];
  for (Index j = j0; j < j1; ++j) {
    double* col = out + (j - j0) * ld;
    for (Index c0 = i0; c0 < i1; c0 += detail::kKernelChunk) {
      const Index len = std::min(detail::kKernelChunk, i1 - c0);
      detail::squared_distances(a, c0, len, b, j, 0, d, d2);
      detail::exp_scaled(d2, scale, len, col + (c0 - i0));
    }
  }
}

double gaussian_flops(Index d) { return 3.0 * static_cast<double>(d) + 20.0; }
}  // namespace

RbfKernel::RbfKernel(int dof, double sigma, JointSelection joints) : joints_(std::move(joints)), sigma_(sigma) {
  check(dof, sigma, joints_);
}

PointSet RbfKernel::prepare(const MatrixCRef& X) const {
  PointSet p;
  prepare_into(X, p);
  return p;
}

void RbfKernel::prepare_into(const MatrixCRef& X, PointSet& out) const {
  detail::check_inputs(X, dof(), "rbf");
  detail::raw_features(X, joints_, out);
}

void RbfKernel::tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
                     Index ld) const {
  gaussian_tile(a, i0, i1, b, j0, j1, out, ld, sigma_);
}

double RbfKernel::flops_per_entry() const { return gaussian_flops(joints_.active_count() + 2 * dof()); }

RbfsKernel::RbfsKernel(int dof, double sigma, JointSelection joints) : joints_(std::move(joints)), sigma_(sigma) {
  check(dof, sigma, joints_);
}

PointSet RbfsKernel::prepare(const MatrixCRef& X) const {
  PointSet p;
  prepare_into(X, p);
  return p;
}

void RbfsKernel::prepare_into(const MatrixCRef& X, PointSet& out) const {
  detail::check_inputs(X, dof(), "rbfs");
  detail::trig_features(X, joints_, out);
}

void RbfsKernel::tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
                      Index ld) const {
  gaussian_tile(a, i0, i1, b, j0, j1, out, ld, sigma_);
}

double RbfsKernel::flops_per_entry() const { return gaussian_flops(2 * joints_.active_count() + 2 * dof()); }

}  // namespace dynkern
