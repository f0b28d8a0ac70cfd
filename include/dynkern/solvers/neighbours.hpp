#pragma once
/// \file
/// Fixed-radius neighbour search in a kernel's input map (the rows of a
/// `PointSet`: [cos q, sin q, q̇, q̈] for pol/rbfs/mkl, [q, q̇, q̈] for rbf), for
/// the compactly supported taper of the sparse + low-rank solver.
///
/// Two strategies, chosen per call from a cost estimate, give the same sets:
/// a k-d tree (nanoflann, Debian's libnanoflann-dev), fast when the radius is
/// small for the data (trajectories: points on curves), and a blocked scan
/// whose distances ‖a‖² + ‖b‖² − 2aᵀb come from matrix products, fast when
/// the tree would visit a good part of the points anyway (i.i.d. states in
/// 21–28 dimensions, larger radii). Both only propose candidates: membership
/// is decided by dynkern's own `squared_distance`, so the sets do not depend
/// on the strategy, the thread count or the tree, and j is a neighbour of i
/// exactly when i is one of j. bench/bench_sparse.cpp (BM_Sparse_Pairs) times
/// both; a cell grid was not built: it visits 3^d cells per query, hopeless
/// for the d = 21–28 dimensions of the 7-DOF input maps.

#include <cstdint>
#include <memory>
#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/kernels/point_set.hpp"

namespace dynkern {

/// ‖a_i − b_j‖² = Σ_k (a_ik − b_jk)², summed over the features k in ascending
/// order with one fused multiply-add per term: the same bits for (a, i, b, j)
/// and (b, j, a, i), whatever the call site. Preconditions: equal feature
/// widths, valid row indices. O(d).
double squared_distance(const PointSet& a, Index i, const PointSet& b, Index j);

/// How a search finds its candidates.
enum class NeighbourStrategy {
  Auto,  ///< the cheaper of the two by the estimate of `RadiusNeighbours::scan_is_cheaper`
  Tree,  ///< the k-d tree
  Scan,  ///< the blocked scan over all points
};

/// The pairs within a radius among the indexed points, upper triangle: for
/// each column j, the rows i ≤ j (ascending, j itself included) are
/// row[col_ptr[j] .. col_ptr[j+1]).
struct RadiusPairs {
  std::vector<std::int64_t> col_ptr;  ///< n + 1 offsets
  std::vector<std::int64_t> row;      ///< row indices
};

/// A search structure over the rows of a point set (copied: the index owns
/// its points and can outlive the `PointSet` it was built from; copies of an
/// index share them). Built in O(n log n). Queries are const and may run
/// concurrently.
class RadiusNeighbours {
 public:
  /// An empty index (no points).
  RadiusNeighbours() = default;
  /// Indexes the rows of `points`. Throws `InvalidArgument` for a non-finite
  /// feature or more than 2³² − 1 points.
  explicit RadiusNeighbours(const PointSet& points);

  /// Number of indexed points n.
  Index size() const;
  /// Feature width d of the indexed points.
  Index dimension() const;

  /// The indices j (ascending) of the indexed points with
  /// `squared_distance(queries, i, points, j) < radius²`, into `out` (cleared
  /// first), by the tree. Throws `InvalidArgument` unless radius > 0 is
  /// finite and the query's width matches.
  void find(const PointSet& queries, Index i, double radius, std::vector<Index>& out) const;

  /// The same for the query rows [q0, q1): out[i − q0] for row i, by
  /// `strategy` (Auto: decided on these rows). Parallel over the rows.
  void find_block(const PointSet& queries, Index q0, Index q1, double radius,
                  std::vector<std::vector<Index>>& out, NeighbourStrategy strategy = NeighbourStrategy::Auto) const;

  /// Every pair of indexed points within `radius` (upper triangle, the
  /// diagonal included), by `strategy`. Parallel over fixed blocks of
  /// columns: the result does not depend on the thread count.
  RadiusPairs pairs(double radius, NeighbourStrategy strategy = NeighbourStrategy::Auto) const;

  /// The cost estimate behind `Auto`: runs the tree on up to 64 evenly spaced
  /// rows of `queries`, counts the point coordinates it reads, and returns
  /// true when a scan of all n points per query would read fewer than
  /// `ratio` times as many (the ratios used: src/solvers/neighbours.cpp).
  /// `mean_found` (optional) receives the mean number of neighbours of those
  /// rows. Deterministic (counts, not times).
  bool scan_is_cheaper(const PointSet& queries, double radius, double ratio, double* mean_found = nullptr) const;

  /// The indexed points (a copy, n × d column-major).
  PointSet points() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

/// The reference: every point j with `squared_distance(queries, i, points, j) < radius²`,
/// ascending, by scanning all n points one by one. O(n·d).
std::vector<Index> brute_force_neighbours(const PointSet& points, const PointSet& queries, Index i, double radius);

}  // namespace dynkern
