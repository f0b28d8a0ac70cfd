#include "dynkern/kernels/kernel.hpp"

#include <string>

#include "dynkern/core/error.hpp"

namespace dynkern {

namespace {
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

Kernel::Variant make_variant(const KernelParams& p) {
  if (p.inputs != 0) {
    if (p.type != KernelType::Rbf) {
      throw_invalid("kernel", std::string("rbf on general inputs (") + to_string(p.type) +
                                  " needs the robot layout: columns q, qd, qdd of N joints)",
                    to_string(p.type));
    }
    if (p.dof != 0 || !p.ignore_q.empty()) {
      throw_invalid("general inputs", "no dof and no ignore_q (rbf on " + std::to_string(p.inputs) + " columns)",
                    "dof " + std::to_string(p.dof) + ", " + std::to_string(p.ignore_q.size()) + " ignored joints");
    }
    return RbfKernel::general(p.inputs, p.sigma);
  }
  JointSelection joints(p.dof, p.ignore_q);
  switch (p.type) {
    case KernelType::Pol: return PolKernel(p.dof, p.sigma, joints);
    case KernelType::Rbf: return RbfKernel(p.dof, p.sigma, joints);
    case KernelType::Rbfs: return RbfsKernel(p.dof, p.sigma, joints);
    case KernelType::Mkl: return MklKernel(p.dof, p.sigma, p.sigma_rbfs, p.delta, joints, p.trace_scale);
  }
  throw_invalid("kernel type", "pol, rbf, rbfs or mkl", std::to_string(static_cast<int>(p.type)));
}
}  // namespace

const char* to_string(KernelType type) {
  switch (type) {
    case KernelType::Pol: return "pol";
    case KernelType::Rbf: return "rbf";
    case KernelType::Rbfs: return "rbfs";
    case KernelType::Mkl: return "mkl";
  }
  return "unknown";
}

KernelType parse_kernel_type(std::string_view name) {
  for (KernelType t : {KernelType::Pol, KernelType::Rbf, KernelType::Rbfs, KernelType::Mkl}) {
    if (name == to_string(t)) return t;
  }
  throw_invalid("kernel", "one of pol, rbf, rbfs, mkl", "'" + std::string(name) + "'");
}

Kernel::Kernel(const KernelParams& params) : kernel_(make_variant(params)) {}

KernelParams Kernel::params() const {
  KernelParams p;
  p.type = type();
  p.dof = dof();
  p.ignore_q = joints().ignored();
  if (const auto* rbf = std::get_if<RbfKernel>(&kernel_)) p.inputs = rbf->general_inputs();
  visit(Overloaded{
      [&](const MklKernel& k) {
        p.sigma = k.sigma_pol();
        p.sigma_rbfs = k.sigma_rbfs();
        p.delta = k.delta();
        p.trace_scale = k.trace_scale();
      },
      [&](const auto& k) { p.sigma = k.sigma(); },
  });
  return p;
}

int Kernel::dof() const {
  return visit([](const auto& k) { return k.dof(); });
}

Index Kernel::input_count() const {
  if (const auto* rbf = std::get_if<RbfKernel>(&kernel_)) return rbf->input_count();
  return 3 * static_cast<Index>(dof());
}

const JointSelection& Kernel::joints() const {
  return visit([](const auto& k) -> const JointSelection& { return k.joints(); });
}

std::string Kernel::describe() const {
  const KernelParams p = params();
  std::string s = std::string(to_string(p.type)) + "(sigma=" + format_value(p.sigma);
  if (p.type == KernelType::Mkl) {
    s += ", sigma_rbfs=" + format_value(p.sigma_rbfs) + ", delta=" + format_value(p.delta) +
         ", trace_scale=" + format_value(p.trace_scale);
  }
  if (!p.ignore_q.empty()) {
    s += ", ignore_q=";
    for (std::size_t k = 0; k < p.ignore_q.size(); ++k) s += (k ? "," : "") + std::to_string(p.ignore_q[k]);
  }
  return s + ")";
}

PointSet Kernel::prepare(const MatrixCRef& X) const {
  return visit([&](const auto& k) { return k.prepare(X); });
}

void Kernel::prepare_into(const MatrixCRef& X, PointSet& out) const {
  visit([&](const auto& k) { k.prepare_into(X, out); });
}

void Kernel::tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
                  Index ld) const {
  visit([&](const auto& k) { k.tile(a, i0, i1, b, j0, j1, out, ld); });
}

double Kernel::diagonal(const PointSet& a, Index i) const {
  return visit([&](const auto& k) { return k.diagonal(a, i); });
}

Index Kernel::feature_count() const {
  return visit([](const auto& k) { return k.feature_count(); });
}

double Kernel::flops_per_entry() const {
  return visit([](const auto& k) { return k.flops_per_entry(); });
}

Kernel Kernel::fitted_to(const PointSet& train) const {
  if (const auto* mkl = std::get_if<MklKernel>(&kernel_)) return Kernel(mkl->with_trace_scale_of(train));
  return *this;
}

Kernel Kernel::fitted_to(const distributed::Partition& rows, const PointSet& train) const {
  const auto* mkl = std::get_if<MklKernel>(&kernel_);
  if (mkl == nullptr) return *this;
  const distributed::Communicator& comm = *rows.comm;
  if (comm.size() == 1) {
    Kernel k = *this;
    comm.run([&] { k = fitted_to(train); });
    return k;
  }
  double trace = 0.0;
  comm.run([&] {
    if (train.features.cols() != mkl->feature_count()) {
      throw_invalid("mkl training features", std::to_string(mkl->feature_count()) + " columns",
                    std::to_string(train.features.cols()));
    }
    for (Index i = 0; i < train.size(); ++i) trace += mkl->pol().diagonal(train, i);
  });
  comm.sum(&trace, 1);
  Kernel out = *this;
  comm.run([&] {
    if (rows.total == 0) throw_invalid("training set size", ">= 1 sample", "0");
    out = Kernel(MklKernel(mkl->dof(), mkl->sigma_pol(), mkl->sigma_rbfs(), mkl->delta(), mkl->joints(),
                           static_cast<double>(rows.total) / trace));
  });
  return out;
}

}  // namespace dynkern
