#pragma once
/// \file
/// Choice of the m Nyström centres among the n training points (SPEC §6):
/// uniform sampling, approximate ridge-leverage-score sampling, and greedy
/// pivoted Cholesky. All are seeded (dynkern's own RNG) and bitwise
/// reproducible at every thread count. docs/solvers.md compares them.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/tiles/gram.hpp"

namespace dynkern {

/// How Nyström centres are chosen.
enum class CentreSelection {
  Uniform,   ///< m distinct points uniformly at random
  Leverage,  ///< m distinct points with probabilities ∝ approximate ridge leverage scores
  Pivoted,   ///< greedy pivoted Cholesky: each centre maximises the residual diagonal
};

/// "uniform", "leverage" or "pivoted".
const char* to_string(CentreSelection method);
/// Parses a method name; throws `InvalidArgument` naming the accepted names.
CentreSelection parse_centre_selection(std::string_view name);

/// Options of `select_centres`.
struct CentreOptions {
  CentreSelection method = CentreSelection::Uniform;
  /// Seed of every random choice (uniform sample, leverage sketch and draw,
  /// pivoted candidate pool).
  std::uint64_t seed = 0;
  /// Ridge λ of the leverage scores τ_i(λ) = [K(K + λI)⁻¹]_ii (> 0; the
  /// Nyström fit passes its smallest λ when this is 0).
  double leverage_lambda = 0.0;
  /// Size s of the uniform sketch the leverage scores are estimated from
  /// (0: min(n, max(m, 256))).
  Index leverage_sketch = 0;
  /// Pivoted Cholesky runs on a uniformly drawn pool of this many candidates
  /// when n is larger (0: all n points). Memory 8·pool·m bytes. The pool does
  /// not depend on m, so the selection stays nested.
  Index pivot_pool = 20000;
  TileOptions tiles;

  /// True when the options are usable; otherwise false with the reason in `why`.
  bool is_valid(std::string* why) const;
  /// Throws `InvalidArgument` naming the first invalid option.
  void validate() const;
};

/// m distinct indices of [0, n), uniformly at random: the first m entries of
/// a seeded random permutation (so the rank-m set is a prefix of the rank-M
/// set for M > m). Throws unless 1 ≤ m ≤ n. O(n).
std::vector<Index> uniform_centres(Index n, Index m, std::uint64_t seed);

/// Approximate ridge leverage scores λ·τ̃_i (the n sampling weights of
/// `leverage_score_centres`, before flooring): k_ii − K_iS (K_SS + λ(s/n)I)⁻¹ K_Si
/// for a uniform sketch S of `sketch` points (0: min(n, 256)); with s = n they
/// are exactly λ·[K(K + λI)⁻¹]_ii. Throws unless λ > 0. O(n·s² + n·s·d).
Vector approximate_leverage_scores(const Kernel& kernel, const PointSet& points, double lambda, Index sketch,
                                   std::uint64_t seed, const TileOptions& tiles = {});

/// m distinct indices drawn without replacement with probabilities
/// proportional to approximate ridge leverage scores (Alaoui & Mahoney 2015;
/// the one-step estimator of Rudi et al. 2018): with a uniform sketch S of s
/// points, τ̃_i = (k_ii − K_iS (K_SS + λ(s/n)I)⁻¹ K_Si)/λ: the ridge leverage
/// score φ_iᵀ(ΦᵀΦ + λI)⁻¹φ_i with the feature covariance ΦᵀΦ replaced by its
/// subsampled estimate (n/s)·Φ_SᵀΦ_S (Woodbury). Computed by streaming K_nS through the tile engine (memory
/// O(s² + block)); the weighted draw uses exponential keys (Efraimidis &
/// Spirakis 2006) and returns the indices in key order. O(n·s²) flops.
/// Throws unless 1 ≤ m ≤ n and λ > 0.
std::vector<Index> leverage_score_centres(const Kernel& kernel, const PointSet& points, Index m, double lambda,
                                          std::uint64_t seed, Index sketch = 0, const TileOptions& tiles = {});

/// Greedy pivoted Cholesky of K over a candidate pool (all n points when
/// n ≤ pool, else `pool` points drawn uniformly with `seed`, visited in index
/// order): centre k+1 maximises the residual diagonal
/// k_ii − K_iP K_PP⁻¹ K_Pi over the pool (ties → lowest index). The
/// selection is nested: the first m centres of a rank-M run are the rank-m
/// centres. Returns fewer than m centres when the residual vanishes (the pool's
/// kernel matrix has numerical rank < m: every residual ≤ 1e-14·max diag).
/// Blocked and exact: pivots are chosen in panels of 64 from a certified
/// candidate set (residuals only decrease, so a candidate whose residual
/// exceeds every other point's panel-start residual is the true maximum), and
/// the panel's columns are then formed by one dgemm. Memory 8·pool·m bytes;
/// O(pool·m²) flops at the dgemm rate plus O(pool·m) kernel entries.
std::vector<Index> pivoted_cholesky_centres(const Kernel& kernel, const PointSet& points, Index m,
                                            Index pool = 20000, std::uint64_t seed = 0,
                                            const TileOptions& tiles = {});

/// The centres of `options.method` (leverage_lambda must be > 0 for Leverage).
std::vector<Index> select_centres(const Kernel& kernel, const PointSet& points, Index m,
                                  const CentreOptions& options);

// ---- distributed variants (docs/distributed.md) ----
// `points` holds this rank's rows of a point set spread over the ranks of
// rows.comm as `rows` says; the calls are collective, return global row
// indices (the same on every rank) and equal the single-process calls on the
// whole set when the partition is `Partition::local(n)` (bit for bit).
// Errors are agreed: every rank throws the lowest failing rank's.

/// `approximate_leverage_scores` over all rows; returns this rank's scores
/// (rows.count of them). The sketch is the same global sample; its rows are
/// gathered on every rank.
Vector approximate_leverage_scores(const distributed::Partition& rows, const Kernel& kernel, const PointSet& points,
                                   double lambda, Index sketch, std::uint64_t seed, const TileOptions& tiles = {});

/// `leverage_score_centres` over all rows: each rank draws the keys of its
/// own rows from the one seeded stream (skipping the draws of the rows
/// before its own); the m smallest keys of every rank are merged. The same
/// centres as on one process unless two keys tie to within the rounding of
/// the scores (which differ from one P to another in the last bits).
std::vector<Index> leverage_score_centres(const distributed::Partition& rows, const Kernel& kernel,
                                          const PointSet& points, Index m, double lambda, std::uint64_t seed,
                                          Index sketch = 0, const TileOptions& tiles = {});

/// `pivoted_cholesky_centres` over all rows: the pool is the same global
/// sample; each rank holds the pool members among its rows and their rows of
/// the factor (memory 8·m·pool/P bytes). Per panel the ranks' largest
/// residuals are merged into the candidate set, the candidates' features and
/// factor rows are gathered and the panel's pivots chosen on every rank
/// alike; the owner of each pivot then sends its factor row. P = 1 gives the
/// single-process selection bit for bit; other P the same unless two
/// residuals tie to within rounding.
std::vector<Index> pivoted_cholesky_centres(const distributed::Partition& rows, const Kernel& kernel,
                                            const PointSet& points, Index m, Index pool = 20000,
                                            std::uint64_t seed = 0, const TileOptions& tiles = {});

/// `select_centres` over all rows (uniform: `uniform_centres(rows.total, m, seed)`).
std::vector<Index> select_centres(const distributed::Partition& rows, const Kernel& kernel, const PointSet& points,
                                  Index m, const CentreOptions& options);

}  // namespace dynkern
