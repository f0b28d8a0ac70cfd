#pragma once
// Private building blocks of the low-rank solvers (Nyström, random features,
// centre selection): a deterministic right triangular solve, the jittered
// Cholesky factorization of K_mm, the streamed whitened blocks B = K_nm·L^{-T},
// and the feature-space ridge accumulator shared by Nyström and random
// features (ZᵀZ, ZᵀY, per-fold parts). docs/solvers.md explains the numerics.

#include <functional>
#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/solvers/centres.hpp"
#include "dynkern/solvers/variance.hpp"
#include "dynkern/tiles/gram.hpp"
#include "solvers/products.hpp"

namespace dynkern::detail {

/// The training-data checks of the one-process low-rank fits (the sparse +
/// low-rank solver; Nyström checks per rank): n ≥ 1 samples, targets n × k
/// with k ≥ 1, all finite (InvalidArgument otherwise).
void check_training_targets(const PointSet& train, const MatrixCRef& targets);

/// B ← B·L^{-T}, i.e. solves X·Lᵀ = B for X, with L the lower triangle of the
/// m × m matrix `l` and B r × m. The rows are independent: fixed chunks of
/// 512 rows are solved in parallel, each by Eigen's blocked (single-threaded)
/// triangular solve. Bitwise identical at every thread count. O(r·m²) flops.
void solve_right_lower_transposed(const MatrixCRef& l, MatrixRef b);

/// Cholesky factor of K + εI with the smallest jitter ε of the ladder
/// 0, τ, 10τ, 100τ, … (τ = m·2⁻⁵²·max diag K) for which the factorization
/// succeeds and every pivot L_jj² is at least τ (smaller pivots are rounding
/// noise and would amplify it through L^{-1}).
struct JitteredCholesky {
  Status status = Status::NotComputed;
  std::string message;
  Matrix l;             ///< m × m; lower triangle holds L (upper part unspecified)
  double jitter = 0.0;  ///< ε added to the diagonal
};

/// Factorizes `k` (m × m symmetric, lower triangle read) with the jitter
/// ladder above, at most up to ε = 1e-2·mean diag. O(m³/3) per attempt.
JitteredCholesky factor_with_jitter(const MatrixCRef& k);

/// The start of every Nyström-type solver: the centres' features (rows
/// `centres` of `train`) and the jittered factor of their kernel matrix
/// K_mm (`factor_with_jitter`). Throws `InvalidArgument` for no centres.
/// O(m²·d) kernel work and O(m³/3) per jitter attempt.
struct CentreFactor {
  PointSet centres;
  JitteredCholesky chol;
};
CentreFactor factor_centre_gram(const Kernel& kernel, const PointSet& train, const std::vector<Index>& centres,
                                const TileOptions& tiles);
/// As above for a training set spread over ranks (`train`: this rank's rows
/// of `rows`; `centres`: global row ids, the same on every rank): the
/// centres' rows gathered on every rank (exact copies), and every rank
/// factorizes the same K_mm, so the factor is the same bits everywhere.
/// Collective; errors agreed.
CentreFactor factor_centre_gram(const distributed::Partition& rows, const Kernel& kernel, const PointSet& train,
                                const std::vector<Index>& centres, const TileOptions& tiles);

/// Estimated 2-norm condition number of A = L·Lᵀ (L: the lower triangle of
/// the m × m `l`, nonsingular): trace(A) (≥ λ_max, ≤ m·λ_max) times a
/// power-iteration estimate of λ_max(A⁻¹) from a fixed start vector (two
/// triangular solves per step; it stops when the estimate changes by less
/// than 10⁻³ in a step, after at most 30). The power estimate never exceeds
/// λ_max(A⁻¹); after k steps it is at least |c|^{1/k}·λ_max(A⁻¹), c the start
/// vector's component in the lowest eigenspace — so κ̂ lies in about
/// [|c|^{1/k}·κ, m·κ]. O(m²) per step; deterministic.
double condition_estimate(const MatrixCRef& l);

/// Row-block size for streaming r × m blocks of about 16 MiB (fixed for a
/// given m, so results do not depend on the machine or the thread count).
Index default_block_rows(Index m);

/// The streaming options every centre-based solver shares: block_rows ≥ 0
/// (0 = automatic), tile size ≥ 1, valid centre options. False with the
/// reason in `why` (when not null) for the first that is not.
bool streaming_options_valid(Index block_rows, const TileOptions& tiles, const CentreOptions& centres,
                             std::string* why);
/// As `streaming_options_valid`, first checking the rank m ≥ 1 (the options
/// of the Nyström and sparse + low-rank solvers).
bool centre_solver_options_valid(Index rank, Index block_rows, const TileOptions& tiles, const CentreOptions& centres,
                                 std::string* why);

/// Streams B = K(x, c)·L^{-T} by blocks of `block_rows` rows of x:
/// consume(first_row, B_block). K blocks come from the tile engine
/// (`for_each_row_block`). Memory O(block_rows·m).
void for_each_whitened_block(const Kernel& kernel, const PointSet& x, const PointSet& centres,
                             const MatrixCRef& l, Index block_rows,
                             const std::function<void(Index first_row, MatrixRef block)>& consume,
                             const TileOptions& tiles);

/// The centres of a low-rank solver: `select_centres` with `options` and the
/// solver's tiles, after checking 1 ≤ rank ≤ n; for leverage sampling without
/// a λ of its own, the smallest of the fit's `lambda` (or 1e-6·mean diag K
/// when that is 0).
std::vector<Index> choose_centres(const Kernel& kernel, const PointSet& train, Index rank, const CentreOptions& options,
                                  const std::vector<double>& lambda, const TileOptions& tiles);

/// As above for a training set spread over ranks (`train`: this rank's rows
/// of `rows`); the result (global row indices) is the same on every rank.
/// Collective.
std::vector<Index> choose_centres(const distributed::Partition& rows, const Kernel& kernel, const PointSet& train,
                                  Index rank, const CentreOptions& options, const std::vector<double>& lambda,
                                  const TileOptions& tiles);

/// Rows `rows` of a point set (a copy).
PointSet select_rows(const PointSet& points, const std::vector<Index>& rows);

/// Rows `global` (indices into the whole set) of a point set spread over
/// ranks as `rows` says (`points`: this rank's rows), on every rank: exact
/// copies (`distributed::gather_rows`). With one rank, `select_rows`. Collective.
PointSet select_rows(const distributed::Partition& rows, const PointSet& points, const std::vector<Index>& global);

/// Σᵢ k(xᵢ, xᵢ) over this rank's points, summed over the ranks (in rank
/// order); with one rank the sequential sum over the points. Collective.
double diagonal_sum(const distributed::Partition& rows, const Kernel& kernel, const PointSet& points);

/// Ridge regression in a feature space of dimension D, accumulated from
/// streamed blocks of features Z (rows = samples): G = ZᵀZ (lower triangle,
/// add_gram_tn), C = ZᵀY, and yᵀy per output. With `folds` > 0 every quantity is
/// kept per fold, so that the system of "all folds but f" is the sum of the
/// other folds' parts: all folds and all λ from one pass over the data.
class FeatureRidge {
 public:
  /// `folds` = 0: one accumulator; otherwise one per fold id in [0, folds).
  FeatureRidge(Index dim, Index outputs, int folds = 0);

  /// Adds the rows of Z (r × D) with targets Y (r × outputs). Without folds.
  void add(const MatrixCRef& z, const MatrixCRef& y);
  /// Adds rows with their fold ids (`fold[i]` for row i, each in [0, folds)).
  void add(const MatrixCRef& z, const MatrixCRef& y, const int* fold);

  /// Solution of (G + λ_j I) w_j = C_j for every output j (G, C over all rows).
  struct Solution {
    Status status = Status::NotComputed;
    std::string message;
    Matrix w;  ///< D × outputs
    /// With `keep_factors`: R with R·Rᵀ = G + λI per distinct λ (`lambdas`, `factors`).
    VarianceFactors factors;
  };
  Solution solve(const std::vector<double>& lambda, bool keep_factors = false) const;
  /// As above, the same on every rank of `comm` (the parts must be, after
  /// `sum_over`): replicated, or on a ScaLAPACK grid over the ranks when
  /// P > 1 and D ≥ `scalapack_min_dim` (MPI builds) and the factors are not
  /// kept (each rank then factorizes G + λI itself). Collective.
  Solution solve(const std::vector<double>& lambda, const distributed::Communicator& comm, Index scalapack_min_dim,
                 bool keep_factors = false) const;

  /// yᵀ(ZZᵀ + λI)⁻¹y = (yᵀy − Cᵀw)/λ per output for the solution `sol` of
  /// `solve(lambda)` (push-through identity; over all rows — after
  /// `sum_over`, every rank's), NaN where λ = 0.
  /// Loses accuracy when yᵀ(ZZᵀ + λI)⁻¹y·λ is below about 1e-13·yᵀy.
  Vector target_quadratic(const Solution& sol, const std::vector<double>& lambda) const;

  /// Validation mean squared error of fold f for every λ and output, from the
  /// model fitted on the other folds: mse[f](l, j). A λ whose system is not
  /// positive definite gets +inf. `failures` counts those. The parts must be
  /// the same on every rank of `comm` (after `sum_over`): the (fold, λ)
  /// systems are then shared out round-robin over the ranks and the results
  /// gathered, every system solved by the same code whichever rank it falls
  /// to (so the result is the same bits at every P). Collective.
  std::vector<Matrix> cv_errors(const std::vector<double>& lambdas, int* failures,
                                const distributed::Communicator& comm = distributed::self()) const;

  /// Replaces every part by its sum over the ranks of `comm` (in rank order:
  /// `Communicator::sum`), so that each rank's accumulation of its own rows
  /// becomes the accumulation of all rows; one collective call. Nothing
  /// changes with one rank.
  void sum_over(const distributed::Communicator& comm);

  /// Replaces every accumulated G by L⁻¹·G·L⁻ᵀ and C by L⁻¹·C (L lower
  /// triangular D × D): turns the accumulation of K_nmᵀK_nm, K_nmᵀY into that
  /// of BᵀB, BᵀY with B = K_nm·L⁻ᵀ. O(D³) per part.
  void whiten(const MatrixCRef& l);

  Index dim() const { return dim_; }
  Index outputs() const { return outputs_; }
  /// Samples added to fold f (or in total without folds).
  Index count(int f = 0) const { return count_[static_cast<std::size_t>(f)]; }

 private:
  void accumulate(int f, const double* z, Index ldz, Index rows, const double* y, Index ldy);
  Index dim_;
  Index outputs_;
  int folds_;
  std::vector<Matrix> g_;   // per fold (or one): D × D, lower triangle
  std::vector<Matrix> c_;   // D × outputs
  std::vector<Vector> yy_;  // outputs
  std::vector<Index> count_;
  Matrix gather_z_, gather_y_;
};

/// Solves (G + λI)·W = C for the lower-triangle matrix G with one λ per
/// column of C; columns sharing a λ share a factorization. Status on failure.
FeatureRidge::Solution solve_ridge(const Matrix& g, const Matrix& c, const std::vector<double>& lambda,
                                   bool keep_factors = false);

/// Checks a fold assignment: `folds.size() == n`, ids in [0, F), every fold
/// non-empty and F ≥ 2; returns F. Throws `InvalidArgument` otherwise.
int check_folds(const std::vector<int>& folds, Index n);

/// As above for the fold ids of this rank's rows of `rows` (n = rows.count):
/// F and the non-empty folds are checked over all ranks. Collective; throws
/// agreed.
int check_folds(const distributed::Partition& rows, const std::vector<int>& folds);

}  // namespace dynkern::detail
