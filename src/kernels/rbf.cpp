#include "dynkern/kernels/rbf.hpp"

#include "kernels/features.hpp"
#include "kernels/gaussian.hpp"

namespace dynkern {

RbfKernel::RbfKernel(int dof, double sigma, JointSelection joints) : joints_(std::move(joints)), sigma_(sigma) {
  detail::check_dof(dof, joints_);
  detail::check_sigma(sigma, "sigma");
}

RbfKernel RbfKernel::general(int inputs, double sigma) {
  if (inputs < 1) throw_invalid("inputs", ">= 1 column", std::to_string(inputs));
  detail::check_sigma(sigma, "sigma");
  return RbfKernel(GeneralTag{}, inputs, sigma);
}

PointSet RbfKernel::prepare(const MatrixCRef& X) const {
  PointSet p;
  prepare_into(X, p);
  return p;
}

void RbfKernel::prepare_into(const MatrixCRef& X, PointSet& out) const {
  if (inputs_ > 0) {
    detail::check_general_inputs(X, inputs_, "rbf");
    out.features = X;  // Eigen reallocates only when the size differs
    return;
  }
  detail::check_inputs(X, dof(), "rbf");
  detail::raw_features(X, joints_, out);
}

void RbfKernel::tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
                     Index ld) const {
  const detail::GaussianBody body{feature_count(), -0.5 / sigma_};
  detail::run_tile(a, i0, i1, b, j0, j1, out, ld, body);
}

Index RbfKernel::feature_count() const { return inputs_ > 0 ? inputs_ : joints_.active_count() + 2 * dof(); }

double RbfKernel::flops_per_entry() const { return detail::gaussian_flops(feature_count()); }

RbfsKernel::RbfsKernel(int dof, double sigma, JointSelection joints) : joints_(std::move(joints)), sigma_(sigma) {
  detail::check_dof(dof, joints_);
  detail::check_sigma(sigma, "sigma");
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
  const detail::GaussianBody body{feature_count(), -0.5 / sigma_};
  detail::run_tile(a, i0, i1, b, j0, j1, out, ld, body);
}

Index RbfsKernel::feature_count() const { return 2 * joints_.active_count() + 2 * dof(); }

double RbfsKernel::flops_per_entry() const { return detail::gaussian_flops(feature_count()); }

}  // namespace dynkern
