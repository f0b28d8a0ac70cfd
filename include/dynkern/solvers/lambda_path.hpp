#pragma once
/// \file
/// Solving (K + λI)·X = B for a list of λ values with one symmetric K: the
/// λ path of cross-validation. A Cholesky factorization at one λ serves as
/// the preconditioner of conjugate-gradient iterations at the next λ values;
/// a λ whose iterations would cost more than a new factorization is
/// factorized instead (and becomes the preconditioner for the following ones).

#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/types.hpp"
#include "dynkern/solvers/cholesky.hpp"

namespace dynkern {

/// How the λ path is computed.
enum class LambdaPathMethod {
  /// Preconditioned CG from the nearest factorization, falling back to a new
  /// factorization when CG does not converge within the iteration budget.
  Pcg,
  /// A Cholesky factorization for every λ (the plain reference).
  Refactor,
};

/// "pcg" or "refactor".
const char* to_string(LambdaPathMethod method);
/// Parses a method name; throws `InvalidArgument` naming the accepted names.
LambdaPathMethod parse_lambda_path_method(const char* name);

struct LambdaPathOptions {
  LambdaPathMethod method = LambdaPathMethod::Pcg;
  CholeskyBackend backend = CholeskyBackend::Tiled;
  /// Convergence: every column's residual ‖B_j − (K + λI)X_j‖ ≤ tolerance·‖B_j‖.
  double tolerance = 1e-11;
  /// CG iterations allowed per λ, as a multiple of the cost of one
  /// factorization (n³/3 flops) over the cost of one iteration (≈ 3·n²·k
  /// flops, memory-bound): budget = ceil(iteration_budget_factor · n / k),
  /// at least 2. Depends only on n and k, so the path — and the results —
  /// are the same at every thread count. CG also stops early when its observed
  /// convergence rate projects past the budget. Calibrated in docs/performance.md.
  double iteration_budget_factor = 0.01;
  /// Throws `InvalidArgument` for non-positive tolerance or budget factor.
  void validate() const;
};

/// What the path did (for reports and benchmarks).
struct LambdaPathStats {
  int factorizations = 0;
  int cg_solves = 0;       ///< λ values solved by CG
  int cg_iterations = 0;   ///< total CG iterations
  int cg_fallbacks = 0;    ///< λ values whose CG did not converge and were factorized
};

/// The solutions of one λ: `status` Successful and `x` (n × k), or a
/// failure status (K + λI not numerically positive definite) and empty `x`.
struct LambdaSolution {
  double lambda = 0.0;
  Status status = Status::NotComputed;
  Matrix x;
};

/// Solves (K + λ·I)·X = B for every λ of `lambdas` (each finite ≥ 0; any
/// order — they are processed in decreasing order, so that a failing
/// factorization at a small λ does not affect larger ones). `k` is the full
/// symmetric matrix (both triangles), not modified. Results come back in the
/// order of `lambdas`. Memory: one extra n × n buffer. Deterministic.
std::vector<LambdaSolution> solve_lambda_path(const MatrixCRef& k, const MatrixCRef& b,
                                              const std::vector<double>& lambdas,
                                              const LambdaPathOptions& options = {},
                                              LambdaPathStats* stats = nullptr);

}  // namespace dynkern
