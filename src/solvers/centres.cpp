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

Vector approximate_leverage_scores(const distributed::Partition& rows, const Kernel& kernel, const PointSet& points,
                                   double lambda, Index sketch, std::uint64_t seed, const TileOptions& tiles) {
  const Index n = rows.total;
  rows.comm->run([&] {
    if (n < 1) throw_invalid("points", ">= 1", "0");
    if (!(lambda > 0.0) || !std::isfinite(lambda)) {
      throw_invalid("leverage lambda", "a finite value > 0", format_value(lambda));
    }
    if (sketch < 0) throw_invalid("leverage sketch", ">= 0", std::to_string(sketch));
  });
  const Index s = std::min(n, sketch > 0 ? sketch : Index{256});
  std::vector<Index> sample = permutation_prefix(n, s, seed, kSketchStream);
  std::sort(sample.begin(), sample.end());
  const PointSet sk = detail::select_rows(rows, points, sample);
  Vector w(points.size());
  rows.comm->run([&] {
    Matrix kss(s, s);
    gram_symmetric_into(kernel, sk, kss, false, tiles);
    kss.diagonal().array() += lambda * static_cast<double>(s) / static_cast<double>(n);
    const detail::JitteredCholesky chol = detail::factor_with_jitter(kss);
    if (chol.status != Status::Successful) {
      for (Index i = 0; i < points.size(); ++i) w[i] = kernel.diagonal(points, i);  // no usable sketch: the diagonal
      return;
    }
    detail::for_each_whitened_block(
        kernel, points, sk, chol.l, detail::default_block_rows(s),
        [&](Index first, MatrixRef b) {
          for (Index i = 0; i < b.rows(); ++i) w[first + i] = kernel.diagonal(points, first + i) - b.row(i).squaredNorm();
        },
        tiles);
  });
  return w;
}

Vector approximate_leverage_scores(const Kernel& kernel, const PointSet& points, double lambda, Index sketch,
                                   std::uint64_t seed, const TileOptions& tiles) {
  return approximate_leverage_scores(distributed::Partition::local(points.size()), kernel, points, lambda, sketch,
                                     seed, tiles);
}

std::vector<Index> leverage_score_centres(const distributed::Partition& rows, const Kernel& kernel,
                                          const PointSet& points, Index m, double lambda, std::uint64_t seed,
                                          Index sketch, const TileOptions& tiles) {
  const distributed::Communicator& comm = *rows.comm;
  const Index n = rows.total;
  comm.run([&] {
    check_rank(n, m);
    if (sketch < 0) throw_invalid("leverage sketch", ">= 0", std::to_string(sketch));
  });
  Vector w = approximate_leverage_scores(rows, kernel, points, lambda, sketch > 0 ? sketch : std::max<Index>(m, 256),
                                         seed, tiles);
  w = w.cwiseMax(0.0);
  double top = w.size() > 0 ? w.maxCoeff() : -std::numeric_limits<double>::infinity();
  comm.max(&top, 1);
  if (!(top > 0.0) || !std::isfinite(top)) {
    w.setOnes();
  } else {
    w = w.cwiseMax(1e-12 * top);
  }
  // Weighted sampling without replacement: the m smallest keys E_i / w_i
  // with E_i standard exponential, E_i from draw i of one stream (this rank
  // skips the draws of the rows before its own).
  Rng rng(seed, kLeverageDrawStream);
  for (Index i = 0; i < rows.first; ++i) rng.next_u64();
  const Index local = points.size();
  std::vector<double> key(static_cast<std::size_t>(local));
  for (Index i = 0; i < local; ++i) key[static_cast<std::size_t>(i)] = -std::log(1.0 - rng.uniform()) / w[i];
  auto less = [](double ka, Index a, double kb, Index b) { return ka < kb || (ka == kb && a < b); };
  std::vector<Index> order(static_cast<std::size_t>(local));
  std::iota(order.begin(), order.end(), Index{0});
  const Index keep = std::min(m, local);
  std::partial_sort(order.begin(), order.begin() + keep, order.end(), [&](Index a, Index b) {
    return less(key[static_cast<std::size_t>(a)], a, key[static_cast<std::size_t>(b)], b);
  });
  if (comm.size() == 1) {
    order.resize(static_cast<std::size_t>(m));
    return order;
  }
  // Every rank's m smallest (key, global row), merged: the m smallest overall.
  std::vector<double> mine;
  for (Index t = 0; t < keep; ++t) {
    const Index i = order[static_cast<std::size_t>(t)];
    mine.push_back(key[static_cast<std::size_t>(i)]);
    mine.push_back(static_cast<double>(rows.first + i));
  }
  const std::vector<double> all = comm.gather(mine.data(), mine.size());
  std::vector<std::pair<double, Index>> merged;
  for (std::size_t at = 0; at + 1 < all.size(); at += 2) merged.emplace_back(all[at], static_cast<Index>(all[at + 1]));
  std::partial_sort(merged.begin(), merged.begin() + m, merged.end(),
                    [&](const auto& a, const auto& b) { return less(a.first, a.second, b.first, b.second); });
  std::vector<Index> out(static_cast<std::size_t>(m));
  for (Index t = 0; t < m; ++t) out[static_cast<std::size_t>(t)] = merged[static_cast<std::size_t>(t)].second;
  return out;
}

std::vector<Index> leverage_score_centres(const Kernel& kernel, const PointSet& points, Index m, double lambda,
                                          std::uint64_t seed, Index sketch, const TileOptions& tiles) {
  return leverage_score_centres(distributed::Partition::local(points.size()), kernel, points, m, lambda, seed, sketch,
                                tiles);
}

namespace {

constexpr double kChosen = -std::numeric_limits<double>::infinity();

// The pivoted Cholesky's state on one rank: its members of the candidate
// pool (pool positions offset … offset + count − 1, in pool order = global
// row order), their residual diagonals d and their rows of the factor L.
struct PivotState {
  const PointSet* pts = nullptr;  // this rank's pool members (`points` itself, or `own`)
  PointSet own;
  Index offset = 0;  // pool position of the first of them
  Index size = 0;    // pool size s over all ranks
  std::vector<Index> starts;        // pool position of each rank's first member, and s
  Vector d;
  Matrix L;  // count × m
  double tol = 0.0;

  Index count() const { return pts->size(); }
  bool owns(Index pos) const { return pos >= offset && pos < offset + count(); }
  int owner(Index pos) const {
    return static_cast<int>(std::upper_bound(starts.begin(), starts.end(), pos) - starts.begin()) - 1;
  }
};

// The T largest residuals over the pool (ties → lowest position) and the
// largest one outside them (−∞ when none): every rank's T + 1 largest,
// merged.
void panel_candidates(const distributed::Communicator& comm, const PivotState& st, Index T, std::vector<Index>& cand,
                      Vector& dc, double& bound) {
  auto by_residual = [](double da, Index a, double db, Index b) { return da > db || (da == db && a < b); };
  const Index local_keep = std::min(st.count(), T + 1);
  std::vector<Index> order(static_cast<std::size_t>(st.count()));
  std::iota(order.begin(), order.end(), Index{0});
  std::partial_sort(order.begin(), order.begin() + local_keep, order.end(),
                    [&](Index a, Index b) { return by_residual(st.d[a], a, st.d[b], b); });
  std::vector<double> mine;
  for (Index t = 0; t < local_keep; ++t) {
    mine.push_back(st.d[order[static_cast<std::size_t>(t)]]);
    mine.push_back(static_cast<double>(st.offset + order[static_cast<std::size_t>(t)]));
  }
  const std::vector<double> all = comm.size() == 1 ? mine : comm.gather(mine.data(), mine.size());
  std::vector<std::pair<double, Index>> merged;
  for (std::size_t at = 0; at + 1 < all.size(); at += 2) merged.emplace_back(all[at], static_cast<Index>(all[at + 1]));
  const Index sorted = std::min<Index>(static_cast<Index>(merged.size()), T + 1);
  std::partial_sort(merged.begin(), merged.begin() + sorted, merged.end(),
                    [&](const auto& a, const auto& b) { return by_residual(a.first, a.second, b.first, b.second); });
  bound = T < st.size ? merged[static_cast<std::size_t>(T)].first : kChosen;
  cand.resize(static_cast<std::size_t>(T));
  dc.resize(T);
  for (Index t = 0; t < T; ++t) {
    cand[static_cast<std::size_t>(t)] = merged[static_cast<std::size_t>(t)].second;
    dc[t] = merged[static_cast<std::size_t>(t)].first;
  }
}

// The candidates' features and their rows of the first k columns of L, from
// their owners.
void gather_candidates(const distributed::Communicator& comm, const PivotState& st, const std::vector<Index>& cand,
                       Index k, PointSet& cpts, Matrix& lc) {
  const auto T = static_cast<Index>(cand.size());
  const Index f = st.pts->features.cols();
  cpts.features.resize(T, f);
  lc.resize(T, k);
  if (comm.size() == 1) {
    for (Index t = 0; t < T; ++t) {
      const Index i = cand[static_cast<std::size_t>(t)] - st.offset;
      cpts.features.row(t) = st.pts->features.row(i);
      if (k > 0) lc.row(t) = st.L.row(i).head(k);  // (row() of a T x 0 matrix offsets a null pointer: UB)
    }
    return;
  }
  std::vector<double> mine;
  for (Index t = 0; t < T; ++t) {
    const Index pos = cand[static_cast<std::size_t>(t)];
    if (!st.owns(pos)) continue;
    const Index i = pos - st.offset;
    mine.push_back(static_cast<double>(t));
    for (Index c = 0; c < f; ++c) mine.push_back(st.pts->features(i, c));
    for (Index c = 0; c < k; ++c) mine.push_back(st.L(i, c));
  }
  const std::vector<double> all = comm.gather(mine.data(), mine.size());
  const auto record = static_cast<std::size_t>(1 + f + k);
  for (std::size_t at = 0; at + record <= all.size(); at += record) {
    const auto t = static_cast<Index>(all[at]);
    for (Index c = 0; c < f; ++c) cpts.features(t, c) = all[at + 1 + static_cast<std::size_t>(c)];
    for (Index c = 0; c < k; ++c) lc(t, c) = all[at + 1 + static_cast<std::size_t>(f + c)];
  }
}

// Chooses up to b pivots among the candidates (replicated on every rank): the
// candidate with the largest residual, updated by the pivots chosen so far in
// the panel, as long as it is certified (larger than `bound`). Returns the
// chosen candidate positions; sets `exhausted` when the first residual is
// below the tolerance.
std::vector<Index> choose_panel(const Matrix& kcc, const Matrix& lc, Vector dc,
                                const std::vector<Index>& cand, Index k, Index b, double bound, double tol,
                                bool& exhausted) {
  const auto T = static_cast<Index>(cand.size());
  Matrix pc(T, b);
  std::vector<Index> chosen;  // candidate positions, in pivot order
  for (Index j = 0; j < b; ++j) {
    Index best = -1;
    for (Index t = 0; t < T; ++t) {
      if (dc[t] == kChosen) continue;
      if (best < 0 || dc[t] > dc[best] ||
          (dc[t] == dc[best] && cand[static_cast<std::size_t>(t)] < cand[static_cast<std::size_t>(best)])) {
        best = t;
      }
    }
    if (best < 0) break;
    if (!(dc[best] > tol)) {
      if (j == 0) exhausted = true;
      break;
    }
    if (j > 0 && !(dc[best] > bound)) break;  // cannot certify: end the panel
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

// The panel's columns of L over this rank's pool members (kernel columns
// minus the earlier panels' contribution, then the panel's own pivots one
// by one; the owner of each pivot sends its row of L and its pivot value).
// Appends the accepted pivots (pool positions) and returns their number.
Index apply_panel(const distributed::Communicator& comm, const Kernel& kernel, PivotState& st,
                  const std::vector<Index>& panel, const PointSet& ppts, const Matrix& lp, Index k,
                  std::vector<Index>& pivots, bool& exhausted, const TileOptions& tiles) {
  const auto bp = static_cast<Index>(panel.size());
  Matrix c;
  comm.run([&] {
    c.resize(st.count(), bp);
    gram_cross_into(kernel, *st.pts, ppts, c, tiles);
    if (k > 0) detail::add_product_nt(c, st.L.leftCols(k), lp, -1.0);
  });
  std::vector<double> message;
  for (Index j = 0; j < bp; ++j) {
    const Index pos = panel[static_cast<std::size_t>(j)];
    const int root = st.owner(pos);
    // The pivot row's entries of the panel's earlier columns, then its updated pivot.
    message.assign(static_cast<std::size_t>(j + 1), 0.0);
    if (st.owns(pos)) {
      const Index i = pos - st.offset;
      if (j > 0) c.col(j).noalias() -= st.L.middleCols(k, j) * st.L.row(i).segment(k, j).transpose();
      for (Index q = 0; q < j; ++q) message[static_cast<std::size_t>(q)] = st.L(i, k + q);
      message[static_cast<std::size_t>(j)] = c(i, j);
    }
    comm.broadcast(message.data(), message.size() * sizeof(double), root);
    if (!st.owns(pos) && j > 0) {
      const Eigen::Map<const Vector> row(message.data(), j);
      c.col(j).noalias() -= st.L.middleCols(k, j) * row;
    }
    const double piv = message[static_cast<std::size_t>(j)];
    if (!(piv > st.tol)) {
      exhausted = true;
      return j;
    }
    st.L.col(k + j) = c.col(j) / std::sqrt(piv);
    st.d -= st.L.col(k + j).cwiseAbs2();
    if (st.owns(pos)) st.d[pos - st.offset] = kChosen;
    pivots.push_back(pos);
  }
  return bp;
}

// The pivoted Cholesky's start on this rank: the pool (`pool` > 0: that many
// rows drawn from the seed, `members` their global rows ascending; 0: every
// row), this rank's members, their diagonals and the tolerance. Collective.
void start_pivots(const distributed::Partition& rows, const Kernel& kernel, const PointSet& points, Index m,
                  Index pool, std::uint64_t seed, PivotState& st, std::vector<Index>& members) {
  const distributed::Communicator& comm = *rows.comm;
  comm.run([&] {
    if (pool == 0) {
      st.pts = &points;
      st.offset = rows.first;
    } else {
      members = permutation_prefix(rows.total, pool, seed, kPoolStream);
      std::sort(members.begin(), members.end());
      const auto lo = std::lower_bound(members.begin(), members.end(), rows.first);
      const auto hi = std::lower_bound(members.begin(), members.end(), rows.first + rows.count);
      std::vector<Index> local;
      for (auto it = lo; it != hi; ++it) local.push_back(*it - rows.first);
      st.offset = lo - members.begin();
      st.own = detail::select_rows(points, local);
      st.pts = &st.own;
    }
    st.size = pool == 0 ? rows.total : pool;
    st.d.resize(st.count());
    for (Index i = 0; i < st.count(); ++i) st.d[i] = kernel.diagonal(*st.pts, i);
    st.L.resize(st.count(), m);
  });
  const std::vector<std::int64_t> offsets = comm.gather(static_cast<std::int64_t>(st.offset));
  st.starts.assign(offsets.begin(), offsets.end());
  double max_diag = st.count() > 0 ? st.d.maxCoeff() : -std::numeric_limits<double>::infinity();
  comm.max(&max_diag, 1);
  st.tol = 1e-14 * max_diag;
}

}  // namespace

std::vector<Index> pivoted_cholesky_centres(const distributed::Partition& rows, const Kernel& kernel,
                                            const PointSet& points, Index m, Index pool, std::uint64_t seed,
                                            const TileOptions& tiles) {
  const distributed::Communicator& comm = *rows.comm;
  const Index n = rows.total;
  comm.run([&] {
    check_rank(n, m);
    if (pool < 0) throw_invalid("pivot pool", ">= 0", std::to_string(pool));
    if (pool > 0 && pool < n && pool < m) throw_invalid("pivot pool", ">= rank " + std::to_string(m), std::to_string(pool));
  });
  // The pool (global rows, ascending; empty = every row) and this rank's members of it.
  const bool whole = !(pool > 0 && pool < n);
  std::vector<Index> members;
  PivotState st;
  start_pivots(rows, kernel, points, m, whole ? 0 : pool, seed, st, members);

  std::vector<Index> pivots;  // pool positions
  pivots.reserve(static_cast<std::size_t>(m));
  bool exhausted = false;
  Index k = 0;
  while (k < m && !exhausted) {
    const Index b = std::min(kPanel, m - k);
    const Index T = std::min(st.size, kCandidates);
    std::vector<Index> cand;
    Vector dc;
    double bound = kChosen;
    panel_candidates(comm, st, T, cand, dc, bound);
    if (!(dc[0] > st.tol)) break;
    PointSet cpts;
    Matrix lc;
    gather_candidates(comm, st, cand, k, cpts, lc);
    std::vector<Index> chosen;
    comm.run([&] {
      Matrix kcc(T, T);
      gram_symmetric_into(kernel, cpts, kcc, true, tiles);
      chosen = choose_panel(kcc, lc, dc, cand, k, b, bound, st.tol, exhausted);
    });
    const auto bp = static_cast<Index>(chosen.size());
    if (bp == 0) break;
    std::vector<Index> panel(static_cast<std::size_t>(bp));
    std::vector<Index> at(static_cast<std::size_t>(bp));
    for (Index j = 0; j < bp; ++j) {
      at[static_cast<std::size_t>(j)] = chosen[static_cast<std::size_t>(j)];
      panel[static_cast<std::size_t>(j)] = cand[static_cast<std::size_t>(chosen[static_cast<std::size_t>(j)])];
    }
    const PointSet ppts = detail::select_rows(cpts, at);
    Matrix lp(bp, k);
    if (k > 0) {
      for (Index j = 0; j < bp; ++j) lp.row(j) = lc.row(at[static_cast<std::size_t>(j)]);
    }
    const Index accepted = apply_panel(comm, kernel, st, panel, ppts, lp, k, pivots, exhausted, tiles);
    k += accepted;
  }
  std::vector<Index> out(pivots.size());
  for (std::size_t i = 0; i < pivots.size(); ++i) {
    out[i] = whole ? pivots[i] : members[static_cast<std::size_t>(pivots[i])];
  }
  return out;
}

std::vector<Index> pivoted_cholesky_centres(const Kernel& kernel, const PointSet& points, Index m, Index pool,
                                            std::uint64_t seed, const TileOptions& tiles) {
  return pivoted_cholesky_centres(distributed::Partition::local(points.size()), kernel, points, m, pool, seed, tiles);
}

std::vector<Index> select_centres(const distributed::Partition& rows, const Kernel& kernel, const PointSet& points,
                                  Index m, const CentreOptions& options) {
  rows.comm->run([&] { options.validate(); });
  switch (options.method) {
    case CentreSelection::Uniform: {
      std::vector<Index> out;
      rows.comm->run([&] { out = uniform_centres(rows.total, m, options.seed); });
      return out;
    }
    case CentreSelection::Leverage:
      return leverage_score_centres(rows, kernel, points, m, options.leverage_lambda, options.seed,
                                    options.leverage_sketch, options.tiles);
    case CentreSelection::Pivoted:
      return pivoted_cholesky_centres(rows, kernel, points, m, options.pivot_pool, options.seed, options.tiles);
  }
  throw_invalid("centres", "uniform, leverage or pivoted", std::to_string(static_cast<int>(options.method)));
}

std::vector<Index> select_centres(const Kernel& kernel, const PointSet& points, Index m, const CentreOptions& options) {
  return select_centres(distributed::Partition::local(points.size()), kernel, points, m, options);
}

}  // namespace dynkern
