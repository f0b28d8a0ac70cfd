#include "dynkern/solvers/centres.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "solvers/lowrank_detail.hpp"

namespace dynkern {

namespace {

// Stream ids of the seed, one per random choice (docs/solvers.md).
constexpr std::uint64_t kUniformStream = 0x11;
constexpr std::uint64_t kPoolStream = 0x12;
constexpr std::uint64_t kSketchStream = 0x13;
constexpr std::uint64_t kLeverageDrawStream = 0x14;

constexpr Index kPanel = 64;       // pivots per panel of the pivoted Cholesky
constexpr Index kCandidates = 256;  // certified candidate set per panel

void check_rank(Index n, Index m) {
  if (n < 1) throw_invalid("points", ">= 1", std::to_string(n));
  if (m < 1 || m > n) {
    throw_invalid("rank", "in [1, n = " + std::to_string(n) + "]", std::to_string(m));
  }
}

std::vector<Index> permutation_prefix(Index n, Index m, std::uint64_t seed, std::uint64_t stream) {
  Rng rng(seed, stream);
  std::vector<Index> perm = random_permutation(n, rng);
  perm.resize(static_cast<std::size_t>(m));
  return perm;
}

}  // namespace

const char* to_string(CentreSelection method) {
  switch (method) {
    case CentreSelection::Uniform: return "uniform";
    case CentreSelection::Leverage: return "leverage";
    case CentreSelection::Pivoted: return "pivoted";
  }
  return "unknown";
}

CentreSelection parse_centre_selection(std::string_view name) {
  for (auto m : {CentreSelection::Uniform, CentreSelection::Leverage, CentreSelection::Pivoted}) {
    if (name == to_string(m)) return m;
  }
  throw_invalid("centres", "one of uniform, leverage, pivoted", "'" + std::string(name) + "'");
}

bool CentreOptions::is_valid(std::string* why) const {
  auto fail = [&](std::string text) {
    if (why != nullptr) *why = std::move(text);
    return false;
  };
  if (!(leverage_lambda >= 0.0) || !std::isfinite(leverage_lambda)) {
    return fail("leverage_lambda: expected a finite value >= 0, got " + format_value(leverage_lambda));
  }
  if (leverage_sketch < 0) return fail("leverage_sketch: expected >= 0, got " + std::to_string(leverage_sketch));
  if (pivot_pool < 0) return fail("pivot_pool: expected >= 0, got " + std::to_string(pivot_pool));
  if (tiles.tile_size < 1) return fail("tile_size: expected >= 1, got " + std::to_string(tiles.tile_size));
  return true;
}

void CentreOptions::validate() const { throw_unless_valid(*this); }

std::vector<Index> uniform_centres(Index n, Index m, std::uint64_t seed) {
  check_rank(n, m);
  return permutation_prefix(n, m, seed, kUniformStream);
}

Vector approximate_leverage_scores(const Kernel& kernel, const PointSet& points, double lambda, Index sketch,
                                   std::uint64_t seed, const TileOptions& tiles) {
  const Index n = points.size();
  if (n < 1) throw_invalid("points", ">= 1", "0");
  if (!(lambda > 0.0) || !std::isfinite(lambda)) throw_invalid("leverage lambda", "a finite value > 0", format_value(lambda));
  if (sketch < 0) throw_invalid("leverage sketch", ">= 0", std::to_string(sketch));
  const Index s = std::min(n, sketch > 0 ? sketch : Index{256});
  std::vector<Index> sample = permutation_prefix(n, s, seed, kSketchStream);
  std::sort(sample.begin(), sample.end());
  const PointSet sk = detail::select_rows(points, sample);
  Matrix kss(s, s);
  gram_symmetric_into(kernel, sk, kss, false, tiles);
  kss.diagonal().array() += lambda * static_cast<double>(s) / static_cast<double>(n);
  const detail::JitteredCholesky chol = detail::factor_with_jitter(kss);
  Vector w(n);
  if (chol.status != Status::Successful) {
    for (Index i = 0; i < n; ++i) w[i] = kernel.diagonal(points, i);  // no usable sketch: the diagonal
    return w;
  }
  detail::for_each_whitened_block(
      kernel, points, sk, chol.l, detail::default_block_rows(s),
      [&](Index first, MatrixRef b) {
        for (Index i = 0; i < b.rows(); ++i) w[first + i] = kernel.diagonal(points, first + i) - b.row(i).squaredNorm();
      },
      tiles);
  return w;
}

std::vector<Index> leverage_score_centres(const Kernel& kernel, const PointSet& points, Index m, double lambda,
                                          std::uint64_t seed, Index sketch, const TileOptions& tiles) {
  const Index n = points.size();
  check_rank(n, m);
  if (sketch < 0) throw_invalid("leverage sketch", ">= 0", std::to_string(sketch));
  Vector w = approximate_leverage_scores(kernel, points, lambda, sketch > 0 ? sketch : std::max<Index>(m, 256), seed,
                                         tiles);
  w = w.cwiseMax(0.0);
  const double top = w.maxCoeff();
  if (!(top > 0.0) || !std::isfinite(top)) {
    w.setOnes();
  } else {
    w = w.cwiseMax(1e-12 * top);
  }
  // Weighted sampling without replacement: the m smallest keys E_i / w_i
  // with E_i standard exponential.
  Rng rng(seed, kLeverageDrawStream);
  std::vector<double> key(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) key[static_cast<std::size_t>(i)] = -std::log(1.0 - rng.uniform()) / w[i];
  std::vector<Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Index{0});
  auto less = [&](Index a, Index b) {
    const double ka = key[static_cast<std::size_t>(a)];
    const double kb = key[static_cast<std::size_t>(b)];
    return ka < kb || (ka == kb && a < b);
  };
  std::partial_sort(order.begin(), order.begin() + m, order.end(), less);
  order.resize(static_cast<std::size_t>(m));
  return order;
}

namespace {

constexpr double kChosen = -std::numeric_limits<double>::infinity();  // residual of a chosen pivot

// The blocked pivoted Cholesky over the pool's points: the residual
// diagonal, the columns of L found so far and their pivots (pool positions).
struct PivotedCholesky {
  Vector d;
  Matrix L;
  std::vector<Index> pivots;
  Index k = 0;              // columns of L found
  double tol = 0.0;         // residuals at or below it are exhausted
  bool exhausted = false;
};

// A panel's candidates: the T largest residuals (ties → lowest index), and
// `bound`, the largest residual outside them at the start of the panel.
struct Candidates {
  std::vector<Index> cand;
  double bound = kChosen;
};

Candidates panel_candidates(const Vector& d, std::vector<Index>& order) {
  const auto s = static_cast<Index>(order.size());
  const Index T = std::min(s, kCandidates);
  std::iota(order.begin(), order.end(), Index{0});
  auto by_residual = [&](Index a, Index c) { return d[a] > d[c] || (d[a] == d[c] && a < c); };
  const Index sorted = std::min(s, T + 1);
  std::partial_sort(order.begin(), order.begin() + sorted, order.end(), by_residual);
  Candidates c;
  c.bound = T < s ? d[order[static_cast<std::size_t>(T)]] : kChosen;
  c.cand.assign(order.begin(), order.begin() + T);
  return c;
}

// Up to b pivots among the candidates (their positions in `c.cand`, in pivot
// order), by pivoted Cholesky on the candidates' own kernel block updated by
// the columns found so far. A pivot is taken only while it is certified (its
// residual above every residual outside the candidates); the first residual
// at or below the tolerance exhausts the factorization.
std::vector<Index> panel_pivots(const Kernel& kernel, const PointSet& pts, const Candidates& c, Index b,
                                PivotedCholesky& st, const TileOptions& tiles) {
  const auto T = static_cast<Index>(c.cand.size());
  const Index k = st.k;
  const PointSet cpts = detail::select_rows(pts, c.cand);
  Matrix kcc(T, T);
  gram_symmetric_into(kernel, cpts, kcc, true, tiles);
  Matrix lc(T, k);
  if (k > 0) {  // (row() of a T x 0 matrix offsets a null pointer: UB)
    for (Index t = 0; t < T; ++t) lc.row(t) = st.L.row(c.cand[static_cast<std::size_t>(t)]).head(k);
  }
  Vector dc(T);
  for (Index t = 0; t < T; ++t) dc[t] = st.d[c.cand[static_cast<std::size_t>(t)]];
  Matrix pc(T, b);
  std::vector<Index> chosen;
  for (Index j = 0; j < b; ++j) {
    Index best = -1;
    for (Index t = 0; t < T; ++t) {
      if (dc[t] == kChosen) continue;
      if (best < 0 || dc[t] > dc[best] ||
          (dc[t] == dc[best] && c.cand[static_cast<std::size_t>(t)] < c.cand[static_cast<std::size_t>(best)])) {
        best = t;
      }
    }
    if (best < 0) break;
    if (!(dc[best] > st.tol)) {
      if (j == 0) st.exhausted = true;
      break;
    }
    if (j > 0 && !(dc[best] > c.bound)) break;  // cannot certify: end the panel
    Vector col = kcc.col(best);
    if (k > 0) col.noalias() -= lc * lc.row(best).transpose();
    if (j > 0) col.noalias() -= pc.leftCols(j) * pc.row(best).head(j).transpose();
    pc.col(j) = col / std::sqrt(dc[best]);
    dc -= pc.col(j).cwiseAbs2();
    dc[best] = kChosen;
    chosen.push_back(best);
  }
  return chosen;
}

// Adds the panel's pivots (pool positions) to the factorization: their full
// columns over the pool — kernel columns from the tile engine, minus the
// earlier panels' contribution by one product — then one column at a time.
void accept_panel(const Kernel& kernel, const PointSet& pts, const std::vector<Index>& panel, PivotedCholesky& st,
                  const TileOptions& tiles) {
  const auto bp = static_cast<Index>(panel.size());
  const Index k = st.k;
  const PointSet ppts = detail::select_rows(pts, panel);
  Matrix c(pts.size(), bp);
  gram_cross_into(kernel, pts, ppts, c, tiles);
  if (k > 0) {
    Matrix lp(bp, k);
    for (Index j = 0; j < bp; ++j) lp.row(j) = st.L.row(panel[static_cast<std::size_t>(j)]).head(k);
    detail::add_product_nt(c, st.L.leftCols(k), lp, -1.0);
  }
  Index accepted = 0;
  for (Index j = 0; j < bp; ++j) {
    const Index p = panel[static_cast<std::size_t>(j)];
    if (j > 0) c.col(j).noalias() -= st.L.middleCols(k, j) * st.L.row(p).segment(k, j).transpose();
    const double piv = c(p, j);
    if (!(piv > st.tol)) {
      st.exhausted = true;
      break;
    }
    st.L.col(k + j) = c.col(j) / std::sqrt(piv);
    st.d -= st.L.col(k + j).cwiseAbs2();
    st.d[p] = kChosen;
    st.pivots.push_back(p);
    ++accepted;
  }
  st.k += accepted;
}

}  // namespace

std::vector<Index> pivoted_cholesky_centres(const Kernel& kernel, const PointSet& points, Index m, Index pool,
                                            std::uint64_t seed, const TileOptions& tiles) {
  const Index n = points.size();
  check_rank(n, m);
  if (pool < 0) throw_invalid("pivot pool", ">= 0", std::to_string(pool));
  std::vector<Index> members;
  if (pool > 0 && pool < n) {
    if (pool < m) throw_invalid("pivot pool", ">= rank " + std::to_string(m), std::to_string(pool));
    members = permutation_prefix(n, pool, seed, kPoolStream);
    std::sort(members.begin(), members.end());
  } else {
    members.resize(static_cast<std::size_t>(n));
    std::iota(members.begin(), members.end(), Index{0});
  }
  const PointSet pts = detail::select_rows(points, members);
  const Index s = pts.size();

  PivotedCholesky st;
  st.d.resize(s);
  for (Index i = 0; i < s; ++i) st.d[i] = kernel.diagonal(pts, i);
  st.tol = 1e-14 * st.d.maxCoeff();
  st.L.resize(s, m);
  st.pivots.reserve(static_cast<std::size_t>(m));
  std::vector<Index> order(static_cast<std::size_t>(s));
  while (st.k < m && !st.exhausted) {
    const Candidates c = panel_candidates(st.d, order);
    if (!(st.d[c.cand[0]] > st.tol)) break;
    const std::vector<Index> chosen = panel_pivots(kernel, pts, c, std::min(kPanel, m - st.k), st, tiles);
    if (chosen.empty()) break;
    std::vector<Index> panel(chosen.size());
    for (std::size_t j = 0; j < chosen.size(); ++j) panel[j] = c.cand[static_cast<std::size_t>(chosen[j])];
    accept_panel(kernel, pts, panel, st, tiles);
  }
  std::vector<Index> out(st.pivots.size());
  for (std::size_t i = 0; i < st.pivots.size(); ++i) out[i] = members[static_cast<std::size_t>(st.pivots[i])];
  return out;
}

std::vector<Index> select_centres(const Kernel& kernel, const PointSet& points, Index m, const CentreOptions& options) {
  options.validate();
  switch (options.method) {
    case CentreSelection::Uniform: return uniform_centres(points.size(), m, options.seed);
    case CentreSelection::Leverage:
      return leverage_score_centres(kernel, points, m, options.leverage_lambda, options.seed, options.leverage_sketch,
                                    options.tiles);
    case CentreSelection::Pivoted:
      return pivoted_cholesky_centres(kernel, points, m, options.pivot_pool, options.seed, options.tiles);
  }
  throw_invalid("centres", "uniform, leverage or pivoted", std::to_string(static_cast<int>(options.method)));
}

}  // namespace dynkern
