#pragma once
/// \file
/// `Kernel`: any of the four kernels behind one value type, the boundary at
/// which the library dispatches at run time (the tile engine itself is
/// generic over the concrete kernel types).

#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "dynkern/distributed/communicator.hpp"
#include "dynkern/kernels/mkl.hpp"
#include "dynkern/kernels/pol.hpp"
#include "dynkern/kernels/rbf.hpp"

namespace dynkern {

/// The four kernels of SPEC §2, in the order of `Kernel::Variant`.
enum class KernelType { Pol, Rbf, Rbfs, Mkl };

/// "pol", "rbf", "rbfs" or "mkl".
const char* to_string(KernelType type);
/// Parses a kernel name; throws `InvalidArgument` naming the accepted names.
KernelType parse_kernel_type(std::string_view name);

/// Kernel parameters in one flat record (the CLI's and the model file's view).
struct KernelParams {
  KernelType type = KernelType::Rbfs;  ///< which kernel
  int dof = 0;                         ///< robot degrees of freedom N
  double sigma = 1.0;        ///< pol's, rbf's or rbfs's σ; mkl's pol σ
  double sigma_rbfs = 1.0;   ///< mkl's rbfs σ
  double delta = 0.5;        ///< mkl's δ
  double trace_scale = 1.0;  ///< mkl's n / tr K_pol
  std::vector<int> ignore_q; ///< 1-based joints whose angle is ignored
  /// rbf on general data (SPEC §9): the input width d of rows x1..xd, with
  /// dof = 0 and no ignore_q; 0 = the robot layout (3N columns q, q̇, q̈).
  int inputs = 0;
};

/// Any of the four kernels (a value type). Code that touches kernel matrices
/// takes a `Kernel` and goes through the tile engine (dynkern/tiles/gram.hpp),
/// which dispatches once per call to the concrete kernel's inlined tile code.
class Kernel {
 public:
  using Variant = std::variant<PolKernel, RbfKernel, RbfsKernel, MklKernel>;

  /// Implicit from any concrete kernel.
  Kernel(PolKernel k) : kernel_(std::move(k)) {}    // NOLINT(google-explicit-constructor)
  /// Implicit from any concrete kernel.
  Kernel(RbfKernel k) : kernel_(std::move(k)) {}    // NOLINT(google-explicit-constructor)
  /// Implicit from any concrete kernel.
  Kernel(RbfsKernel k) : kernel_(std::move(k)) {}   // NOLINT(google-explicit-constructor)
  /// Implicit from any concrete kernel.
  Kernel(MklKernel k) : kernel_(std::move(k)) {}    // NOLINT(google-explicit-constructor)
  /// Builds and validates the kernel described by `params` (throws
  /// `InvalidArgument` as the concrete constructors do, and for general
  /// inputs with any kernel but rbf: pol, rbfs and mkl need the robot layout).
  explicit Kernel(const KernelParams& params);

  /// Which of the four kernels this is.
  KernelType type() const { return static_cast<KernelType>(kernel_.index()); }
  /// The flat parameter record (round-trips through `Kernel(const KernelParams&)`).
  KernelParams params() const;
  /// Robot degrees of freedom N (0 for rbf on general inputs).
  int dof() const;
  /// Columns of the raw inputs the kernel takes: 3N, or d on general inputs.
  Index input_count() const;
  /// The joints whose angles the kernel uses.
  const JointSelection& joints() const;
  /// A one-line description, e.g. "rbfs(sigma=2)".
  std::string describe() const;

  /// The concrete kernel's `prepare`: per-sample features of the rows of X (n × 3N).
  PointSet prepare(const MatrixCRef& X) const;
  /// The concrete kernel's `prepare_into` (no allocation when `out` fits).
  void prepare_into(const MatrixCRef& X, PointSet& out) const;
  /// Columns of the features `prepare` produces.
  Index feature_count() const;
  /// The concrete kernel's `tile` (see `PolKernel::tile` for the contract).
  void tile(const PointSet& a, Index i0, Index i1, const PointSet& b, Index j0, Index j1, double* out,
            Index ld) const;
  /// k(a_i, a_i). O(N).
  double diagonal(const PointSet& a, Index i) const;
  /// Floating-point operations per kernel entry (benchmark counters).
  double flops_per_entry() const;

  /// For mkl: a copy with the trace scale of `train`; other kernels: a copy.
  Kernel fitted_to(const PointSet& train) const;
  /// As above for a training set spread over ranks (`train`: this rank's
  /// rows of `rows`): mkl's scale n / Σᵢ k_pol(xᵢ, xᵢ) over all rows, the
  /// ranks' sums added in rank order; the same on every rank, and with one
  /// rank the same bits as `fitted_to(train)`. Collective (docs/distributed.md).
  Kernel fitted_to(const distributed::Partition& rows, const PointSet& train) const;

  /// The concrete kernel.
  const Variant& variant() const { return kernel_; }
  /// Calls `f` with the concrete kernel (one dispatch; `f` is instantiated per kernel).
  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), kernel_);
  }

 private:
  Variant kernel_;
};

}  // namespace dynkern
