#pragma once
/// \file
/// Sparse + low-rank kernel ridge regression (SPEC §6; the "full-scale
/// approximation" of Sang & Huang 2012): the kernel matrix is replaced by
///
///     K̃ = Q + S,   Q = K_nm (K_mm + εI)⁻¹ K_mn = U Uᵀ,   U = K_nm L⁻ᵀ,
///     S = (K − Q) ∘ T,   T_ij = φ_{d,k}(‖φ(x_i) − φ(x_j)‖ / r),
///
/// a Nyström part over m centres (the global, smooth structure) plus the
/// Nyström residual K − Q — positive semi-definite, a Schur complement —
/// multiplied entry by entry by Wendland's compactly supported taper, which is
/// positive definite in R^d for d the width of the kernel's input map φ
/// ([cos q, sin q, q̇, q̈] or [q, q̇, q̈]), so S is sparse and positive
/// semi-definite (Schur product theorem) and K̃ is a kernel matrix.
///
/// The fit solves (S + λI + U Uᵀ)·α = y per output: CHOLMOD's Cholesky
/// factorization of the sparse A = S + λI (one symbolic analysis for every
/// λ, one numeric factorization per distinct λ) and the Woodbury identity for
/// the rank-m part, α = A⁻¹(y − U β) with (I + UᵀA⁻¹U)·β = UᵀA⁻¹y. The
/// prediction is
///
///     f(x) = Σ_c k(x, c)·w_c + Σ_{j : ‖φ(x) − φ(x_j)‖ < r} T(x, x_j)·(k(x, x_j) − k_m(x)ᵀ g_j)·α_j,
///
/// with w = (K_mm + εI)⁻¹ K_mn α and g_j = (K_mm + εI)⁻¹ k_m(x_j).
/// docs/sparse-lowrank.md has the derivation, the numerics and the study.
///
/// Everything is bitwise reproducible at every thread count (CHOLMOD runs with
/// OpenBLAS at one thread; its multi-column solves are split into fixed
/// blocks of columns solved in parallel).

#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/solvers/centres.hpp"
#include "dynkern/solvers/neighbours.hpp"
#include "dynkern/solvers/taper.hpp"
#include "dynkern/solvers/variance.hpp"
#include "dynkern/tiles/gram.hpp"

namespace dynkern {

/// How CHOLMOD stores the factor of S + λI.
enum class SparseFactorization {
  Auto,        ///< CHOLMOD's choice: supernodal when flops / nnz(L) ≥ 40
  Simplicial,  ///< column by column, no BLAS
  Supernodal,  ///< dense supernodes through BLAS (at one OpenBLAS thread: see the file comment)
};

/// "auto", "simplicial" or "supernodal".
const char* to_string(SparseFactorization mode);
/// Parses a factorization name; throws `InvalidArgument` naming the accepted ones.
SparseFactorization parse_sparse_factorization(std::string_view name);

/// Options of the sparse + low-rank solver.
struct SparseLowRankOptions {
  /// Number of centres m of the low-rank part (≥ 1, at most n).
  Index rank = 200;
  /// Centre selection (method, seed, ...), as for Nyström.
  CentreOptions centres;
  /// Wendland smoothness k ∈ {0, 1, 2} (C⁰, C², C⁴).
  int taper_smoothness = 1;
  SparseFactorization factorization = SparseFactorization::Auto;
  /// The fit refuses (status, before the numeric factorization) when the
  /// factor would need more than this many bytes (0: no limit).
  double max_factor_bytes = 8.0 * (1ull << 30);
  /// Training rows per streamed kernel block (0: about 16 MiB per block).
  Index block_rows = 0;
  TileOptions tiles;
  /// Keep what the predictive variance under Q + S needs in
  /// `SparseLowRankFit::variance`: L (K_mm + εI = L·Lᵀ), and per distinct λ
  /// the sparse factor of A = S + λI and R (R·Rᵀ = I + UᵀA⁻¹U).
  bool keep_variance = false;

  /// True when usable; otherwise false with the reason in `why`.
  bool is_valid(std::string* why) const;
  /// Throws `InvalidArgument` naming the first invalid option.
  void validate() const;
};

/// What a fit did: sizes, memory and time per phase.
struct SparseLowRankStats {
  Index samples = 0;           ///< n
  Index rank = 0;              ///< m
  Index nnz = 0;               ///< stored entries of S: upper triangle with the diagonal
  double neighbours = 0.0;     ///< mean points within r per sample, itself included: (2·nnz − n)/n
  double factor_nnz = 0.0;     ///< entries of the Cholesky factor L (CHOLMOD's count)
  double fill = 0.0;           ///< factor_nnz / nnz
  double factor_flops = 0.0;   ///< flops of one numeric factorization
  bool supernodal = false;     ///< the factor's storage
  std::string ordering;        ///< fill-reducing ordering CHOLMOD used ("amd", "metis", ...)
  std::string neighbour_search;  ///< how the pairs were found: "tree" or "scan" (neighbours.hpp)
  int factorizations = 0;      ///< numeric factorizations (one per distinct λ)
  double basis_bytes = 0.0;    ///< 8·n·m: U (later the residual basis g_j)
  double sparse_bytes = 0.0;   ///< S in compressed columns: 16·nnz + 8·(n + 1)
  double factor_bytes = 0.0;   ///< CHOLMOD's peak allocation (the factor and its workspace)
  double centre_seconds = 0.0;     ///< centre selection
  double basis_seconds = 0.0;      ///< K_mm + its Cholesky, U = K_nm L⁻ᵀ
  double neighbour_seconds = 0.0;  ///< the k-d tree and the pairs within r
  double assembly_seconds = 0.0;   ///< S's entries (kernel values and residuals)
  double analysis_seconds = 0.0;   ///< CHOLMOD's ordering and symbolic analysis
  double factor_seconds = 0.0;     ///< numeric factorizations (all λ)
  double solve_seconds = 0.0;      ///< Woodbury: solves with U and y, capacitance matrices
  double total_seconds = 0.0;
};

/// Outcome of a sparse + low-rank fit.
struct SparseLowRankFit {
  Status status = Status::NotComputed;
  std::string message;         ///< what went wrong and what to do, when not successful
  std::vector<Index> centres;  ///< indices of the centres among the training points
  double jitter = 0.0;         ///< ε added to K_mm's diagonal
  WendlandTaper taper;         ///< the taper used (radius, d = the input map's width, k)
  Matrix alpha;                ///< n × k: the coefficients of the training points
  Matrix centre_weights;       ///< m × k: w = (K_mm + εI)⁻¹ K_mn α, the low-rank part
  Matrix residual_basis;       ///< m × n: column j is g_j = (K_mm + εI)⁻¹ k_m(x_j)
  /// yᵀ(Q + S + λI)⁻¹y = yᵀα per output.
  Vector target_quadratic;
  /// With `SparseLowRankOptions::keep_variance` (solvers/variance.hpp).
  VarianceFactors variance;
  SparseLowRankStats stats;
  Index rank() const { return static_cast<Index>(centres.size()); }
};

/// Selects centres with `options.centres` and fits every column of `targets`
/// (n × k) with the taper of support radius `taper_radius` (finite, > 0, in
/// the units of the kernel's input map, after the model's input scaling) and
/// its own λ (`lambda`: one value or one per column, finite and
/// ≥ 0; λ = 0 fails unless S is positive definite). Time: n·m kernel
/// entries + n·m² flops for U, the neighbour search, nnz(S)·(m + d) for S,
/// then per distinct λ one sparse factorization and 2m + 2k sparse solves
/// with L, plus n·m² flops for the capacitance matrix. Memory: 8·n·m bytes
/// for U plus S and its factor (reported in `stats`).
/// Throws `InvalidArgument` on invalid sizes or options; numerical failure
/// (A not positive definite, a factor above `max_factor_bytes`) is a status.
SparseLowRankFit fit_sparse_lowrank(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                    const std::vector<double>& lambda, double taper_radius,
                                    const SparseLowRankOptions& options);

/// As `fit_sparse_lowrank` with given centres (indices into `train`;
/// `options.rank` and `options.centres` are ignored).
SparseLowRankFit fit_sparse_lowrank_with_centres(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                                 const std::vector<double>& lambda, const std::vector<Index>& centres,
                                                 double taper_radius, const SparseLowRankOptions& options);

/// Predictions (n_test × k) of a fitted expansion at the prepared points
/// `test` (the formula in the file comment). `centres` and `train` are the
/// prepared centres and training points, `neighbours` an index over `train`.
/// Parallel over fixed blocks of test rows; bitwise reproducible at every
/// thread count. O(n_test·(m·d + neighbours·(m + d + k))).
Matrix predict_sparse_lowrank(const Kernel& kernel, const WendlandTaper& taper, const PointSet& centres,
                              const MatrixCRef& centre_weights, const PointSet& train,
                              const RadiusNeighbours& neighbours, const MatrixCRef& alpha,
                              const MatrixCRef& residual_basis, const PointSet& test, const TileOptions& tiles = {});

/// The latent variance under the approximate kernel Q + S divided by s²
/// (docs/uncertainty.md): u(i, l) for the prepared test points and each λ of
/// `factors` (a fit's `SparseLowRankFit::variance`: the prior factor L, and per
/// λ the sparse factor of S + λI and R, R·Rᵀ = I + UᵀA⁻¹U), not clipped; the
/// prior variance k(x, x) of each test point in `prior`. With b = L⁻¹k_m(x),
/// s the tapered residual row of x and A = S + λI:
/// u = (k(x,x) − ‖b‖²) − sᵀA⁻¹s + ‖R⁻¹(b − UᵀA⁻¹s)‖², three terms that are
/// each a variance (no cancellation between large terms). Parallel over fixed
/// blocks of test rows. O(n_t·(m·d + m² + L·(nnz(L_A) + n·m))).
Matrix sparse_lowrank_variance(const Kernel& kernel, const WendlandTaper& taper, const PointSet& centres,
                               const PointSet& train, const RadiusNeighbours& neighbours,
                               const MatrixCRef& residual_basis, const VarianceFactors& factors, const PointSet& test,
                               Vector& prior, const TileOptions& tiles = {});

/// Cross-validation errors of sparse + low-rank KRR.
struct SparseLowRankCvErrors {
  Status status = Status::NotComputed;
  std::string message;
  std::vector<Index> centres;  ///< shared by all folds (chosen on the whole set, inputs only)
  double jitter = 0.0;
  std::vector<double> radii;   ///< the taper radii, as given
  /// mse[r][f](l, j): mean squared validation error on fold f of output j for
  /// radii[r] and lambdas[l], fitted on the other folds. +inf where that
  /// system failed (not positive definite, or its factor too large).
  std::vector<std::vector<Matrix>> mse;
  /// mean_mse[r](l, j): the mean over folds, weighted by fold size.
  std::vector<Matrix> mean_mse;
  /// stats[r]: the pattern of the whole training set for radii[r] (nnz, fill, ...).
  std::vector<SparseLowRankStats> stats;
  int analyses = 0;        ///< symbolic analyses (orderings: one per radius; fold patterns: one per radius and fold)
  int factorizations = 0;  ///< numeric factorizations (one per radius, fold and λ)
  int failures = 0;        ///< (radius, fold, λ) systems that failed
};

/// k-fold cross-validation of sparse + low-rank KRR over `radii` × `lambdas`
/// for every column of `targets` at once. `folds[i]` ∈ [0, F) is sample i's
/// fold (F ≥ 2, none empty). The centres, U and the residual entries are
/// computed once on all of `train` (U and the residual do not depend on the
/// taper; the neighbour search runs once, at the largest radius); fold f's
/// system is the principal submatrix of the training samples, and its
/// validation predictions use the off-diagonal block of the same S. Per
/// radius the fill-reducing ordering is computed once on the whole pattern
/// and restricted to each fold (a principal submatrix inherits the ordering
/// with no more fill), so a fold costs one cheap symbolic analysis, and one
/// numeric factorization per λ. Equal to refitting each fold with
/// `fit_sparse_lowrank_with_centres` on the same centres (up to rounding).
/// With `center_targets`, each fold's training targets are centred (their
/// mean added back to the predictions), as when the model standardises them.
/// Memory: U (8·n·m bytes) and its copy for one fold's training samples, the
/// residual pattern at the largest radius (24 bytes per entry), one S and a
/// fold's factor.
SparseLowRankCvErrors sparse_lowrank_cv_errors(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                               const std::vector<int>& folds, const std::vector<double>& lambdas,
                                               const std::vector<double>& radii, const SparseLowRankOptions& options,
                                               bool center_targets = false);

/// As `sparse_lowrank_cv_errors` with given centres.
SparseLowRankCvErrors sparse_lowrank_cv_errors_with_centres(const Kernel& kernel, const PointSet& train,
                                                            const MatrixCRef& targets, const std::vector<int>& folds,
                                                            const std::vector<double>& lambdas,
                                                            const std::vector<double>& radii,
                                                            const std::vector<Index>& centres,
                                                            const SparseLowRankOptions& options,
                                                            bool center_targets = false);

/// Relative Frobenius error ‖K − K̃‖_F / ‖K‖_F of K̃ = Q + (K − Q)∘T over the
/// points `sample`, with the low-rank part over `centres` (the jitter of the
/// fit) and the taper `taper`; NaN when K_mm cannot be factorized.
/// O(s²·d + s·m² + m³).
double sparse_lowrank_kernel_error(const Kernel& kernel, const PointSet& centres, const PointSet& sample,
                                   const WendlandTaper& taper, const TileOptions& tiles = {});

/// Taper radii at which a sample has about `neighbours[i]` points of `points`
/// within the radius (itself included), estimated from the distances of a
/// fixed, seeded subsample of 256 points to all n points: the
/// (neighbours[i]/n)-quantile of those distances. The default CV grid uses
/// {16, 64, 256}. O(256·n·d).
std::vector<double> taper_radii_for_neighbours(const PointSet& points, const std::vector<double>& neighbours);

}  // namespace dynkern
