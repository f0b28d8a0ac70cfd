#include "dynkern/solvers/neighbours.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nanoflann.hpp>
#include <string>

#include "dynkern/core/error.hpp"

namespace dynkern {

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMajorMap = Eigen::Map<const RowMajor>;

// The canonical squared distance: Σ_k (a_k − b_k)² in ascending k, each step
// one explicit fused multiply-add, so that the bits do not depend on how the
// compiler contracts the loop at a given call site (the tree's queries, the
// scan and `squared_distance` must agree exactly).
inline double canonical_squared_distance(const double* a, Index stride_a, const double* b, Index stride_b, Index d) {
  double s = 0.0;
  for (Index k = 0; k < d; ++k) {
    const double t = a[k * stride_a] - b[k * stride_b];
    s = std::fma(t, t, s);
  }
  return s;
}

// Coordinates the tree reads on this thread (the cost estimate of `Auto`).
thread_local std::uint64_t tree_reads = 0;

}  // namespace

// The types RadiusNeighbours::Impl holds are in a named namespace: in an
// anonymous one GCC warns (-Wsubobject-linkage) when this file is compiled
// inside a unity batch.
namespace neighbours_detail {

// nanoflann's view of the row-major copy of the points.
struct RowMajorPoints {
  std::vector<double> data;
  Index n = 0;
  Index d = 0;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(n); }
  double kdtree_get_pt(std::uint32_t i, std::size_t k) const {
    ++tree_reads;
    return data[static_cast<std::size_t>(i) * static_cast<std::size_t>(d) + k];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

// Collects candidate indices (the tree's own distance only pre-selects).
struct RadiusCandidates {
  double radius;
  std::vector<Index>* out;
  std::size_t size() const { return out->size(); }
  bool full() const { return true; }
  bool addPoint(double dist, std::uint32_t index) {
    if (dist < radius) out->push_back(static_cast<Index>(index));
    return true;
  }
  double worstDist() const { return radius; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Adaptor<double, RowMajorPoints, double, std::uint32_t>,
                                                 RowMajorPoints, -1, std::uint32_t>;

}  // namespace neighbours_detail

namespace {

using neighbours_detail::RadiusCandidates;
using neighbours_detail::RowMajorPoints;
using neighbours_detail::Tree;

// Leaf size of the tree (nanoflann's suggested range is 10–50).
constexpr std::size_t kLeafSize = 16;

// The tree's squared distances and the scan's ‖a‖² + ‖b‖² − 2aᵀb differ from
// the canonical sum by rounding (a few units of 2⁻⁵² of ‖a‖² + ‖b‖² at most
// for d ≤ 100); candidates are taken from a slightly larger ball and then
// decided by the canonical distance.
constexpr double kCandidateSlack = 1e-9;

// Points per block of the scan (a 1024 × 1024 product tile: 8 MiB).
constexpr Index kScanBlock = 1024;
// Query rows per parallel task of a scanning `find_block`.
constexpr Index kScanQueryChunk = 128;
// Columns per parallel task of the tree's `pairs`.
constexpr Index kTreeColumnChunk = 256;
// Tree reads per scan read beyond which the scan is cheaper: a scan read is
// part of a dense matrix product, a tree read a scattered access, so one tree
// read is taken to cost about 16 scan reads (a rough figure, not tuned;
// BM_Sparse_Pairs times both strategies); the triangle of `pairs` scans half
// the points per query.
constexpr double kQueryScanRatio = 16.0;
constexpr double kPairScanRatio = 32.0;

void check_radius(double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius)) throw_invalid("radius", "a finite value > 0", format_value(radius));
}

}  // namespace

struct RadiusNeighbours::Impl {
  neighbours_detail::RowMajorPoints points;
  Vector norms;  // ‖p_j‖², for the scan's filter
  std::unique_ptr<neighbours_detail::Tree> tree;

  // Tree candidates of a contiguous query, decided canonically, ascending.
  void tree_find(const double* query, double r2, std::vector<Index>& out) const {
    out.clear();
    const Index d = points.d;
    if (!tree) {  // d = 0: every point is at distance 0
      for (Index j = 0; j < points.n; ++j) out.push_back(j);
      return;
    }
    RadiusCandidates found{r2 * (1.0 + kCandidateSlack), &out};
    tree->findNeighbors(found, query, nanoflann::SearchParams(32, 0.0f, false));
    const double* base = points.data.data();
    auto far = [&](Index j) { return !(canonical_squared_distance(query, 1, base + j * d, 1, d) < r2); };
    out.erase(std::remove_if(out.begin(), out.end(), far), out.end());
    std::sort(out.begin(), out.end());
  }

  const double* row(Index j) const { return points.data.data() + j * points.d; }
};

double squared_distance(const PointSet& a, Index i, const PointSet& b, Index j) {
  return canonical_squared_distance(a.features.data() + i, a.features.rows(), b.features.data() + j, b.features.rows(),
                                    a.features.cols());
}

RadiusNeighbours::RadiusNeighbours(const PointSet& points) {
  if (!points.features.allFinite()) throw_invalid("neighbour search points", "finite features", "NaN or Inf");
  if (points.size() >= static_cast<Index>(std::numeric_limits<std::uint32_t>::max())) {
    throw_invalid("neighbour search points", "fewer than 2^32 - 1", std::to_string(points.size()));
  }
  auto impl = std::make_shared<Impl>();
  const Index n = points.size();
  const Index d = points.features.cols();
  impl->points.n = n;
  impl->points.d = d;
  impl->points.data.resize(static_cast<std::size_t>(n * d));
  for (Index i = 0; i < n; ++i) {
    for (Index k = 0; k < d; ++k) impl->points.data[static_cast<std::size_t>(i * d + k)] = points.features(i, k);
  }
  impl->norms = points.features.rowwise().squaredNorm();
  if (n > 0 && d > 0) {
    impl->tree = std::make_unique<Tree>(static_cast<int>(d), impl->points,
                                        nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
  }
  impl_ = std::move(impl);
}

Index RadiusNeighbours::size() const { return impl_ ? impl_->points.n : 0; }

Index RadiusNeighbours::dimension() const { return impl_ ? impl_->points.d : 0; }

PointSet RadiusNeighbours::points() const {
  PointSet p;
  if (impl_) p.features = RowMajorMap(impl_->points.data.data(), impl_->points.n, impl_->points.d);
  return p;
}

void RadiusNeighbours::find(const PointSet& queries, Index i, double radius, std::vector<Index>& out) const {
  check_radius(radius);
  if (queries.features.cols() != dimension()) {
    throw_invalid("neighbour query width", std::to_string(dimension()) + " features",
                  std::to_string(queries.features.cols()));
  }
  if (i < 0 || i >= queries.size()) {
    throw_invalid("query index", "in [0, " + std::to_string(queries.size()) + ")", std::to_string(i));
  }
  out.clear();
  if (size() == 0) return;
  thread_local std::vector<double> q;
  q.resize(static_cast<std::size_t>(dimension()));
  for (Index k = 0; k < dimension(); ++k) q[static_cast<std::size_t>(k)] = queries.features(i, k);
  impl_->tree_find(q.data(), radius * radius, out);
}

bool RadiusNeighbours::scan_is_cheaper(const PointSet& queries, double radius, double ratio, double* mean_found) const {
  check_radius(radius);
  if (mean_found != nullptr) *mean_found = 0.0;
  const Index nq = queries.size();
  if (size() == 0 || nq == 0 || !impl_->tree) return false;
  const Index s = std::min<Index>(64, nq);
  std::vector<Index> out;
  std::uint64_t reads = 0;
  double found = 0.0;
  for (Index k = 0; k < s; ++k) {
    const Index i = k * nq / s;
    tree_reads = 0;
    find(queries, i, radius, out);
    reads += tree_reads;
    found += static_cast<double>(out.size());
  }
  if (mean_found != nullptr) *mean_found = found / static_cast<double>(s);
  const double tree_per_query = static_cast<double>(reads) / static_cast<double>(s);
  const double scan_per_query = static_cast<double>(size()) * static_cast<double>(dimension());
  return tree_per_query * ratio > scan_per_query;
}

void RadiusNeighbours::find_block(const PointSet& queries, Index q0, Index q1, double radius,
                                  std::vector<std::vector<Index>>& out, NeighbourStrategy strategy) const {
  check_radius(radius);
  if (queries.features.cols() != dimension()) {
    throw_invalid("neighbour query width", std::to_string(dimension()) + " features",
                  std::to_string(queries.features.cols()));
  }
  if (q0 < 0 || q1 < q0 || q1 > queries.size()) {
    throw_invalid("query rows", "0 <= q0 <= q1 <= " + std::to_string(queries.size()),
                  std::to_string(q0) + ", " + std::to_string(q1));
  }
  const Index nq = q1 - q0;
  out.assign(static_cast<std::size_t>(nq), {});
  if (nq == 0 || size() == 0) return;
  bool scan = strategy == NeighbourStrategy::Scan;
  if (strategy == NeighbourStrategy::Auto) {
    PointSet block;
    block.features = queries.features.middleRows(q0, nq);
    scan = scan_is_cheaper(block, radius, kQueryScanRatio);
  }
  const double r2 = radius * radius;
  const Index n = size();
  const Index d = dimension();
  if (!scan) {
#pragma omp parallel
    {
      std::vector<double> q(static_cast<std::size_t>(d));
#pragma omp for schedule(dynamic, 16)
      for (Index i = 0; i < nq; ++i) {
        for (Index k = 0; k < d; ++k) q[static_cast<std::size_t>(k)] = queries.features(q0 + i, k);
        impl_->tree_find(q.data(), r2, out[static_cast<std::size_t>(i)]);
      }
    }
    return;
  }
  const RowMajorMap p(impl_->points.data.data(), n, d);
  const Index chunks = (nq + kScanQueryChunk - 1) / kScanQueryChunk;
#pragma omp parallel
  {
    RowMajor qb;
    Matrix g;
    Vector qn;
#pragma omp for schedule(dynamic, 1)
    for (Index c = 0; c < chunks; ++c) {
      const Index c0 = c * kScanQueryChunk;
      const Index rows = std::min(kScanQueryChunk, nq - c0);
      qb = queries.features.middleRows(q0 + c0, rows);
      qn = qb.rowwise().squaredNorm();
      for (Index b0 = 0; b0 < n; b0 += kScanBlock) {
        const Index cols = std::min(kScanBlock, n - b0);
        g.noalias() = qb * p.middleRows(b0, cols).transpose();
        for (Index i = 0; i < rows; ++i) {
          auto& list = out[static_cast<std::size_t>(c0 + i)];
          const double* qi = qb.data() + i * d;
          for (Index j = 0; j < cols; ++j) {
            const double scale = qn[i] + impl_->norms[b0 + j];
            const double estimate = scale - 2.0 * g(i, j);
            if (estimate < r2 * (1.0 + kCandidateSlack) + kCandidateSlack * scale &&
                canonical_squared_distance(qi, 1, impl_->row(b0 + j), 1, d) < r2) {
              list.push_back(b0 + j);
            }
          }
        }
      }
    }
  }
}

RadiusPairs RadiusNeighbours::pairs(double radius, NeighbourStrategy strategy) const {
  check_radius(radius);
  const Index n = size();
  const Index d = dimension();
  RadiusPairs result;
  result.col_ptr.assign(static_cast<std::size_t>(n) + 1, 0);
  if (n == 0) return result;
  bool scan = strategy == NeighbourStrategy::Scan;
  if (strategy == NeighbourStrategy::Auto) scan = scan_is_cheaper(points(), radius, kPairScanRatio);
  const double r2 = radius * radius;
  const Index block = scan ? kScanBlock : kTreeColumnChunk;
  const Index blocks = (n + block - 1) / block;
  std::vector<std::vector<std::int64_t>> rows(static_cast<std::size_t>(blocks));
  std::vector<std::int64_t> counts(static_cast<std::size_t>(n), 0);
  if (!scan) {
#pragma omp parallel
    {
      std::vector<Index> found;
#pragma omp for schedule(dynamic, 1)
      for (Index c = 0; c < blocks; ++c) {
        auto& list = rows[static_cast<std::size_t>(c)];
        for (Index j = c * block; j < std::min(n, (c + 1) * block); ++j) {
          impl_->tree_find(impl_->row(j), r2, found);
          const auto end = std::upper_bound(found.begin(), found.end(), j);
          counts[static_cast<std::size_t>(j)] = end - found.begin();
          list.insert(list.end(), found.begin(), end);
        }
      }
    }
  } else {
    const RowMajorMap p(impl_->points.data.data(), n, d);
#pragma omp parallel
    {
      Matrix g;
      std::vector<std::vector<std::int64_t>> cols;
#pragma omp for schedule(dynamic, 1)
      for (Index jb = 0; jb < blocks; ++jb) {
        const Index j0 = jb * block;
        const Index nj = std::min(block, n - j0);
        cols.assign(static_cast<std::size_t>(nj), {});
        for (Index i0 = 0; i0 <= j0; i0 += block) {
          const Index ni = std::min(block, n - i0);
          g.noalias() = p.middleRows(i0, ni) * p.middleRows(j0, nj).transpose();
          for (Index j = 0; j < nj; ++j) {
            const Index gj = j0 + j;
            const Index last = std::min(ni, gj - i0 + 1);  // rows i ≤ j
            for (Index i = 0; i < last; ++i) {
              const double scale = impl_->norms[i0 + i] + impl_->norms[gj];
              const double estimate = scale - 2.0 * g(i, j);
              if (estimate < r2 * (1.0 + kCandidateSlack) + kCandidateSlack * scale &&
                  canonical_squared_distance(impl_->row(i0 + i), 1, impl_->row(gj), 1, d) < r2) {
                cols[static_cast<std::size_t>(j)].push_back(i0 + i);
              }
            }
          }
        }
        auto& list = rows[static_cast<std::size_t>(jb)];
        for (Index j = 0; j < nj; ++j) {
          counts[static_cast<std::size_t>(j0 + j)] = static_cast<std::int64_t>(cols[static_cast<std::size_t>(j)].size());
          list.insert(list.end(), cols[static_cast<std::size_t>(j)].begin(), cols[static_cast<std::size_t>(j)].end());
        }
      }
    }
  }
  for (Index j = 0; j < n; ++j) {
    result.col_ptr[static_cast<std::size_t>(j) + 1] = result.col_ptr[static_cast<std::size_t>(j)] + counts[static_cast<std::size_t>(j)];
  }
  result.row.reserve(static_cast<std::size_t>(result.col_ptr.back()));
  for (auto& r : rows) {
    result.row.insert(result.row.end(), r.begin(), r.end());
    std::vector<std::int64_t>().swap(r);
  }
  return result;
}

std::vector<Index> brute_force_neighbours(const PointSet& points, const PointSet& queries, Index i, double radius) {
  check_radius(radius);
  if (queries.features.cols() != points.features.cols()) {
    throw_invalid("neighbour query width", std::to_string(points.features.cols()) + " features",
                  std::to_string(queries.features.cols()));
  }
  std::vector<Index> out;
  const double r2 = radius * radius;
  for (Index j = 0; j < points.size(); ++j) {
    if (squared_distance(queries, i, points, j) < r2) out.push_back(j);
  }
  return out;
}

}  // namespace dynkern
