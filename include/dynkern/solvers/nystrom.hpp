#pragma once
/// \file
/// Nyström kernel ridge regression (SPEC §6): the kernel matrix is replaced
/// by K̃ = K_nm·K_mm⁻¹·K_mn over m centres chosen among the training points,
/// and f(x) = Σ_j α_j·k(x, c_j) with α = (K_mn·K_nm + λ·K_mm)⁻¹·K_mn·y.
///
/// Numerics (docs/solvers.md): K_mm + εI = L·Lᵀ with the smallest jitter ε
/// that works (reported); the kernel blocks K_nm are streamed block by block
/// (the n × m block is never stored) and G = BᵀB, BᵀY accumulated for the
/// whitened features B = K_nm·L⁻ᵀ — either per block, or, when K_mm + εI is
/// well conditioned, by whitening K_nmᵀK_nm afterwards (`NystromFormulation`);
/// (G + λI)·β = BᵀY is solved by Cholesky and α = L⁻ᵀ·β. G + λI has
/// eigenvalues ≥ λ whatever the conditioning of K_mm, unlike the squared
/// normal equations K_mn·K_nm + λ·K_mm. With jitter the fit is the Nyström
/// fit of K_mm + εI (a ridge of λε on α). Memory O(m² + block·m).
///
/// Everything is bitwise reproducible at every thread count (the tile
/// engine and dynkern's own products, triangular solves and Cholesky on
/// fixed partitions).

#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/solvers/centres.hpp"
#include "dynkern/solvers/variance.hpp"
#include "dynkern/tiles/gram.hpp"

namespace dynkern {

/// How the Nyström system is formed from the streamed kernel blocks.
enum class NystromFormulation {
  /// Normal when it is safe, whitened otherwise: the normal form's extra
  /// rounding in the whitened Gram G is about u·κ·‖G‖ (κ the condition
  /// number of K_mm + εI, ‖G‖ ≤ Σᵢ k(xᵢ, xᵢ)); Auto takes it when the
  /// estimated κ is at most `kNystromNormalMaxCondition` and u·κ·Σᵢ k(xᵢ, xᵢ)
  /// is at most 10⁻³ of the smallest λ (never for λ = 0). A normal-form fit
  /// whose ridge system still fails is redone whitened. It does half the n·m²
  /// flops. The choice and the estimate are reported.
  Auto,
  /// Stream the whitened blocks B = K_nm·L⁻ᵀ (a triangular solve per block)
  /// and accumulate BᵀB: accurate whatever the conditioning of K_mm.
  Whitened,
  /// Accumulate K_nmᵀK_nm, K_nmᵀY directly and whiten the m × m results
  /// afterwards (L⁻¹·K_mnK_nm·L⁻ᵀ): half the n·m² flops, but rounding errors
  /// of size u·‖K_nm‖² are amplified by 1/λ_min(K_mm + εI), i.e. a relative
  /// error of about u·κ(K_mm + εI) in the whitened system.
  Normal,
};

/// "auto", "whitened" or "normal".
const char* to_string(NystromFormulation formulation);
/// Parses a formulation name; throws `InvalidArgument` naming the accepted names.
NystromFormulation parse_nystrom_formulation(const std::string& name);

/// `NystromFormulation::Auto` uses the normal form only up to this estimated
/// condition number of K_mm + εI (and only when λ allows, above).
inline constexpr double kNystromNormalMaxCondition = 1e6;

/// Options of the Nyström solver.
struct NystromOptions {
  /// Number of centres m (≥ 1; at most n). Pivoted selection may return fewer
  /// when the kernel matrix has a lower numerical rank.
  Index rank = 1000;
  /// Centre selection (method, seed, and its own parameters).
  CentreOptions centres;
  /// How the m × m system is formed (docs/solvers.md, "Formulation").
  NystromFormulation formulation = NystromFormulation::Auto;
  /// Training rows per streamed block (0: about 16 MiB of B per block).
  /// Results do not depend on it beyond the summation grouping of BᵀB.
  Index block_rows = 0;
  /// Distributed fits (P > 1 MPI ranks) solve the m × m system on a
  /// ScaLAPACK grid over the ranks from this rank m on, and replicated on
  /// every rank below it (docs/distributed.md, "Nyström"). Single-process
  /// fits ignore it.
  Index scalapack_min_rank = 20000;
  TileOptions tiles;
  /// Keep what the DTC predictive variance needs in `NystromFit::variance`:
  /// L (K_mm + εI = L·Lᵀ) and R (R·Rᵀ = G + λI) per distinct λ, m² doubles each.
  bool keep_variance = false;

  /// True when usable; otherwise false with the reason in `why`.
  bool is_valid(std::string* why) const;
  /// Throws `InvalidArgument` naming the first invalid option.
  void validate() const;
};

/// Outcome of a Nyström fit.
struct NystromFit {
  Status status = Status::NotComputed;
  std::string message;          ///< what went wrong and what to do, when not successful
  std::vector<Index> centres;   ///< indices of the centres among the training points
  Matrix alpha;                 ///< m × k expansion coefficients (empty unless successful)
  double jitter = 0.0;          ///< ε added to K_mm's diagonal (0 when none was needed)
  /// The formulation used (Whitened or Normal; Auto resolved) and, with
  /// Auto, the estimated condition number of K_mm + εI it was chosen on
  /// (0 when the formulation was given).
  NystromFormulation formulation = NystromFormulation::Whitened;
  double condition_estimate = 0.0;
  /// yᵀ(Q + λI)⁻¹y per output, Q = K_nm(K_mm + εI)⁻¹K_mn (NaN for λ = 0).
  Vector target_quadratic;
  /// With `NystromOptions::keep_variance`: prior L and R per λ (solvers/variance.hpp).
  VarianceFactors variance;
  Index rank() const { return static_cast<Index>(centres.size()); }
};

/// Selects centres with `options` and fits every column of `targets`
/// (n × k) with its own λ (`lambda`: one value or one per column, each finite
/// and ≥ 0). The prediction of output j is Σ_c alpha(c, j)·k(x, train_c).
/// Time O(n·m·d) kernel entries + O(n·m²) flops (the triangular solves and
/// symmetric rank update, at the gemm rate) + O(m³) per distinct λ; memory O(m² + block·m).
/// Throws `InvalidArgument` on invalid sizes or options; numerical failure
/// (λ = 0 with a singular G) is a status.
NystromFit fit_nystrom(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                       const std::vector<double>& lambda, const NystromOptions& options = {});

/// As `fit_nystrom` with given centres (indices into `train`, distinct or
/// not; `options.rank` and `options.centres` are ignored).
NystromFit fit_nystrom_with_centres(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                    const std::vector<double>& lambda, const std::vector<Index>& centres,
                                    const NystromOptions& options = {});

/// Cross-validation errors of Nyström KRR from one pass over the data.
struct NystromCvErrors {
  Status status = Status::NotComputed;
  std::string message;
  std::vector<Index> centres;  ///< shared by all folds (chosen on the whole set, inputs only)
  double jitter = 0.0;
  NystromFormulation formulation = NystromFormulation::Whitened;  ///< as in `NystromFit`
  double condition_estimate = 0.0;
  /// mse[f](l, j): mean squared validation error on fold f of output j for
  /// lambdas[l], fitted on all the other folds. +inf where that system was
  /// not positive definite (λ = 0 only).
  std::vector<Matrix> mse;
  /// Mean over folds, weighted by fold size: lambdas × outputs.
  Matrix mean_mse;
  /// Number of (fold, λ) systems that failed.
  int failures = 0;
};

/// k-fold cross-validation of Nyström KRR for every λ of `lambdas` and every
/// column of `targets` at once. `folds[i]` ∈ [0, F) is sample i's fold
/// (F ≥ 2, no fold empty). The per-fold parts G_f = B_fᵀB_f, B_fᵀY_f, Y_fᵀY_f
/// are accumulated in one pass; fold f's training system is the sum of the
/// other folds' parts (= total − fold f), and its validation error is
/// ‖Y_f − B_f β‖² = Y_fᵀY_f − 2βᵀB_fᵀY_f + βᵀG_fβ. Equal to refitting each
/// fold with `fit_nystrom_with_centres` on the same centres (up to rounding;
/// the error formula loses accuracy below about 1e-13·mean(y²)).
/// Centres are chosen once on all of `train` (they see the validation
/// inputs, never their targets). Time: one fit + O(F·m³) per λ; memory
/// O(F·m² + block·m).
NystromCvErrors nystrom_cv_errors(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                  const std::vector<int>& folds, const std::vector<double>& lambdas,
                                  const NystromOptions& options = {});

/// As `nystrom_cv_errors` with given centres.
NystromCvErrors nystrom_cv_errors_with_centres(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                               const std::vector<int>& folds, const std::vector<double>& lambdas,
                                               const std::vector<Index>& centres,
                                               const NystromOptions& options = {});

// ---- distributed variants (docs/distributed.md) ----
// `train`, `targets` and `folds` hold this rank's rows of a training set
// spread over the ranks of rows.comm as `rows` says (a rank may hold none).
// The calls are collective; the results (centres as global row indices,
// α, CV errors) are the same on every rank. Each rank streams its own rows
// in blocks; the accumulated BᵀB, BᵀY (per fold for CV) are summed over the
// ranks in rank order, one collective sum per pass; the m × m solves are
// replicated, the CV's (fold, λ) systems shared out over the ranks. With
// `Partition::local(n)` they are the single-process calls (bit for bit); the
// same P, thread count and seed give the same bits; other P differ in the
// summation order only (relative differences of order 1e-15·cond). Errors
// are agreed: every rank throws the lowest failing rank's.

/// `fit_nystrom` over all rows of `rows`.
NystromFit fit_nystrom(const distributed::Partition& rows, const Kernel& kernel, const PointSet& train,
                       const MatrixCRef& targets, const std::vector<double>& lambda,
                       const NystromOptions& options = {});

/// `fit_nystrom_with_centres` with centres given as global row indices.
NystromFit fit_nystrom_with_centres(const distributed::Partition& rows, const Kernel& kernel, const PointSet& train,
                                    const MatrixCRef& targets, const std::vector<double>& lambda,
                                    const std::vector<Index>& centres, const NystromOptions& options = {});

/// `nystrom_cv_errors` over all rows (`folds`: this rank's rows' fold ids;
/// F and the non-empty folds are checked over all ranks).
NystromCvErrors nystrom_cv_errors(const distributed::Partition& rows, const Kernel& kernel, const PointSet& train,
                                  const MatrixCRef& targets, const std::vector<int>& folds,
                                  const std::vector<double>& lambdas, const NystromOptions& options = {});

/// `nystrom_cv_errors_with_centres` with centres given as global row indices.
NystromCvErrors nystrom_cv_errors_with_centres(const distributed::Partition& rows, const Kernel& kernel,
                                               const PointSet& train, const MatrixCRef& targets,
                                               const std::vector<int>& folds, const std::vector<double>& lambdas,
                                               const std::vector<Index>& centres,
                                               const NystromOptions& options = {});

/// Relative Frobenius error ‖K − K̃‖_F / ‖K‖_F of the Nyström approximation
/// K̃ = K_sm (K_mm + εI)⁻¹ K_ms over the sample points `sample` (indices into
/// `points`), with the centres `centres` and the jitter `factor_with_jitter`
/// picks (the same approximation the fit uses); NaN when K_mm cannot be
/// factorized. O(s²·d + s·m² + m³).
double nystrom_kernel_error(const Kernel& kernel, const PointSet& points, const std::vector<Index>& centres,
                            const std::vector<Index>& sample, const TileOptions& tiles = {});

/// As above with the centres and the sample given as prepared point sets
/// (e.g. a fitted model's centres).
double nystrom_kernel_error(const Kernel& kernel, const PointSet& centres, const PointSet& sample,
                            const TileOptions& tiles = {});

}  // namespace dynkern
