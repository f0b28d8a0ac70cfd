#pragma once
/// \file
/// `Kernel`: any of the four kernels behind one value type, the boundary at
/// which the library dispatches at run time (the tile engine itself is
/// generic over the concrete kernel types).

#include <string>
#include <string_view>
#include <variant>

#include "dynkern/kernels/mkl.hpp"
#include "dynkern/kernels/pol.hpp"
#include "dynkern/kernels/rbf.hpp"

namespace dynkern {

enum class KernelType { Pol, Rbf, Rbfs, Mkl };

/// "pol", "rbf", "rbfs" or "mkl".
const char* to_string(KernelType type);
/// Parses a kernel name; throws `InvalidArgument` naming the accepted names.
KernelType parse_kernel_type(std::string_view name);

/// Kernel parameters in one flat record (the CLI's and the model file's view).
struct KernelParams {
  KernelType type = KernelType::Rbfs;
  int dof = 0;
  double sigma = 1.0;        ///< pol's, rbf's or rbfs's σ; mkl's pol σ
  double sigma_rbfs = 1.0;   ///< mkl's rbfs σ
  double delta = 0.5;        ///< mkl's δ
  double trace_scale = 1.0;  ///< mkl's n / tr K_pol
  std::vector<int> ignore_q; ///< 1-based joints whose angle is ignored
};

class Kernel {
 public:
  using Variant = std::variant<PolKernel, RbfKernel, RbfsKernel, MklKernel>;

  Kernel(PolKernel k) : kernel_(std::move(k)) {}    // NOLINT(google-explicit-constructor)
  Kernel(RbfKernel k) : kernel_(std::move(k)) {}    // NOLINT(google-explicit-constructor)
  Kernel(RbfsKernel k) : kernel_(std::move(k)) {}   // NOLINT(google-explicit-constructor)
  Kernel(MklKernel k) : kernel_(std::move(k)) {}    // NOLINT(google-explicit-constructor)
  /// Builds and validates the kernel described by `params`.
  explicit Kernel(const KernelParams& params);

  KernelType type() const { return static_cast<KernelType>(kernel_.index()); }
  KernelParams params() const;
  int dof() const;
  const JointSelection& joints() const;
  /// A one-line description, e.g. "rbfs(sigma=2)".
  std::string describe() const;

  PointSet prepare(const MatrixCRef& X) const;
  void prepare_into(const MatrixCRef& X, PointSet& out) const;
  void tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
            Index ld) const;
  double diagonal(const PointSet& a, Index i) const;

  /// For mkl: a copy with the trace scale of `train`; other kernels: a copy.
  Kernel fitted_to(const PointSet& train) const;

  const Variant& variant() const { return kernel_; }
  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), kernel_);
  }

 private:
  Variant kernel_;
};

}  // namespace dynkern
