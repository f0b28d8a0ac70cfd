#include "dynkern/solvers/sparse_lowrank.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "dynkern/core/random.hpp"
#include "dynkern/solvers/cholesky.hpp"
#include "dynkern/solvers/exact.hpp"
#include "solvers/lowrank_detail.hpp"
#include "solvers/products.hpp"
#include "solvers/sparse_cholesky.hpp"
#include "solvers/sparse_lowrank_detail.hpp"
#include "core/numbers.hpp"
#include "core/progress.hpp"

namespace dynkern {

namespace {

using Clock = std::chrono::steady_clock;
using detail::SparseSymmetric;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }


// Columns of S per parallel task (neighbour search and assembly), columns of
// U per task of the capacitance matrix, test rows per prediction task: fixed
// partitions, so that results do not depend on the thread count.
constexpr Index kColumnChunk = 256;
constexpr Index kCapacitanceBlock = 16;
constexpr Index kPredictBlock = 256;
constexpr Index kCentreTile = 128;

double integer_power(double x, int e) {
  double r = 1.0;
  for (; e > 0; e >>= 1, x *= x) {
    if ((e & 1) != 0) r *= x;
  }
  return r;
}


// Every option but the rank, which only the variants that choose centres read.
bool settings_valid(const SparseLowRankOptions& o, std::string* why) {
  if (o.taper_smoothness < 0 || o.taper_smoothness > 2) {
    if (why != nullptr) *why = "taper smoothness: expected 0, 1 or 2, got " + std::to_string(o.taper_smoothness);
    return false;
  }
  if (!(o.max_factor_bytes >= 0.0)) {
    if (why != nullptr) *why = "max_factor_bytes: expected >= 0 (0 = no limit), got " + format_value(o.max_factor_bytes);
    return false;
  }
  return detail::streaming_options_valid(o.block_rows, o.tiles, o.centres, why);
}

void validate_solver_options(const SparseLowRankOptions& o) {
  std::string why;
  if (!settings_valid(o, &why)) throw InvalidArgument(why);
}

void check_taper_radius(double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius)) throw_invalid("taper radius", "a finite value > 0", format_value(radius));
}

Index block_rows_for(const SparseLowRankOptions& options, Index m) {
  return options.block_rows > 0 ? options.block_rows : detail::default_block_rows(m);
}

// The low-rank part: the centres, L with K_mm + εI = L·Lᵀ, and Uᵀ (m × n):
// column j is b_j = L⁻¹ k_m(x_j) (rows of the whitened blocks of Nyström).
struct LowRank {
  PointSet centres;
  detail::JitteredCholesky chol;
  Matrix ut;
};

LowRank low_rank_basis(const Kernel& kernel, const PointSet& train, const std::vector<Index>& centres,
                       const SparseLowRankOptions& options) {
  detail::CentreFactor c = detail::factor_centre_gram(kernel, train, centres, options.tiles);
  LowRank lr;
  lr.centres = std::move(c.centres);
  lr.chol = std::move(c.chol);
  if (lr.chol.status != Status::Successful) return lr;
  const auto m = static_cast<Index>(centres.size());
  lr.ut.resize(m, train.size());
  detail::for_each_whitened_block(
      kernel, train, lr.centres, lr.chol.l, block_rows_for(options, m),
      [&](Index first, MatrixRef b) { lr.ut.middleCols(first, b.rows()) = b.transpose(); }, options.tiles);
  return lr;
}

// The pattern of the pairs within `radius`: column j holds the rows i ≤ j
// with ‖φ_i − φ_j‖ < radius (the diagonal included); values left empty.
// Refuses (status) when the estimated pattern alone would exceed the factor
// limit (the factor has at least as many entries as S).
Status neighbour_pattern(const PointSet& train, const RadiusNeighbours& index, double radius,
                         const SparseLowRankOptions& options, SparseSymmetric& s, std::string* strategy,
                         std::string* message) {
  const Index n = train.size();
  double mean_found = 0.0;
  const bool scan = index.scan_is_cheaper(train, radius, 32.0, &mean_found);
  const double estimate = static_cast<double>(n) * (mean_found + 1.0) / 2.0;
  if (options.max_factor_bytes > 0.0 && 8.0 * estimate > options.max_factor_bytes) {
    *message = "the taper radius " + format_value(radius) + " leaves about " + format_value(std::round(mean_found)) +
               " neighbours per sample: its Cholesky factor would need at least " +
               format_value(std::round(8.0 * estimate / (1 << 20))) + " MiB, above the limit of " + format_value(options.max_factor_bytes / (1 << 20)) +
               " MiB: reduce the taper radius (or raise the limit: max_factor_bytes, dynkern fit --max-factor-mib)";
    return Status::NumericalIssue;
  }
  RadiusPairs pairs = index.pairs(radius, scan ? NeighbourStrategy::Scan : NeighbourStrategy::Tree);
  s.n = n;
  s.col_ptr = std::move(pairs.col_ptr);
  s.row = std::move(pairs.row);
  s.value.clear();
  if (strategy != nullptr) *strategy = scan ? "scan" : "tree";
  return Status::Successful;
}

// Fills the values of the pattern: the residual K_ij − b_iᵀb_j (the diagonal,
// ≥ 0 in exact arithmetic, clamped at 0), multiplied by the taper when one is
// given; with `squared` the squared distances of the entries are stored too.
void fill_residuals(const Kernel& kernel, const PointSet& train, const Matrix& ut, SparseSymmetric& s,
                    const WendlandTaper* taper, std::vector<double>* squared) {
  const Index n = s.n;
  s.value.assign(s.row.size(), 0.0);
  if (squared != nullptr) squared->assign(s.row.size(), 0.0);
  const Index chunks = (n + kColumnChunk - 1) / kColumnChunk;
  const Index d = train.features.cols();
  kernel.visit([&](const auto& k) {
#pragma omp parallel
    {
      PointSet gathered;
      std::vector<double> kv;
#pragma omp for schedule(dynamic, 1)
      for (Index c = 0; c < chunks; ++c) {
        for (Index j = c * kColumnChunk; j < std::min(n, (c + 1) * kColumnChunk); ++j) {
          const auto p0 = static_cast<std::size_t>(s.col_ptr[static_cast<std::size_t>(j)]);
          const auto cnt = static_cast<Index>(s.col_ptr[static_cast<std::size_t>(j) + 1]) - static_cast<Index>(p0);
          if (cnt == 0) continue;
          gathered.features.resize(cnt, d);
          for (Index t = 0; t < cnt; ++t) gathered.features.row(t) = train.features.row(s.row[p0 + static_cast<std::size_t>(t)]);
          kv.resize(static_cast<std::size_t>(cnt));
          k.tile(train, j, j + 1, gathered, 0, cnt, kv.data(), 1);
          const auto bj = ut.col(j);
          for (Index t = 0; t < cnt; ++t) {
            const std::size_t p = p0 + static_cast<std::size_t>(t);
            const Index i = s.row[p];
            double r = kv[static_cast<std::size_t>(t)] - ut.col(i).dot(bj);
            if (i == j) r = std::max(r, 0.0);
            const double d2 = squared_distance(train, i, train, j);
            s.value[p] = taper != nullptr ? r * taper->of_squared_distance(d2) : r;
            if (squared != nullptr) (*squared)[p] = d2;
          }
        }
      }
    }
  });
}

// S for a radius r ≤ the pattern's: the entries with d² < r², times the taper.
SparseSymmetric taper_residuals(const SparseSymmetric& residual, const std::vector<double>& squared,
                                const WendlandTaper& taper) {
  SparseSymmetric s;
  s.n = residual.n;
  s.col_ptr.assign(static_cast<std::size_t>(s.n) + 1, 0);
  const double r2 = taper.radius * taper.radius;
  for (Index j = 0; j < s.n; ++j) {
    for (auto p = static_cast<std::size_t>(residual.col_ptr[static_cast<std::size_t>(j)]);
         p < static_cast<std::size_t>(residual.col_ptr[static_cast<std::size_t>(j) + 1]); ++p) {
      if (squared[p] < r2) {
        s.row.push_back(residual.row[p]);
        s.value.push_back(residual.value[p] * taper.of_squared_distance(squared[p]));
      }
    }
    s.col_ptr[static_cast<std::size_t>(j) + 1] = static_cast<std::int64_t>(s.row.size());
  }
  return s;
}

// Symbolic analysis and the factor-size guard.
Status analyse(detail::SparseCholesky& chol, const SparseSymmetric& s, const SparseLowRankOptions& options,
               const std::vector<std::int64_t>* perm, std::string* message) {
  const Status st = chol.analyse(s, options.factorization, perm, message);
  if (st != Status::Successful) return st;
  const double bytes = 8.0 * chol.factor_values();
  if (options.max_factor_bytes > 0.0 && bytes > options.max_factor_bytes) {
    if (message != nullptr) {
      *message = "the Cholesky factor of the sparse residual would need " + format_value(bytes / (1 << 20)) +
                 " MiB (nnz(S) = " + std::to_string(s.nnz()) + ", nnz(L) = " + format_value(chol.factor_nnz()) +
                 "), above the limit of " + format_value(options.max_factor_bytes / (1 << 20)) +
                 " MiB: reduce the taper radius (or raise the limit: max_factor_bytes, dynkern fit --max-factor-mib)";
    }
    return Status::NumericalIssue;
  }
  return Status::Successful;
}

struct Woodbury {
  Status status = Status::NotComputed;
  std::string message;
  Matrix alpha;     // n × k
  Matrix ut_alpha;  // m × k: Uᵀα
  Matrix capacitance;  // m × m: its Cholesky factor R, R·Rᵀ = I + UᵀA⁻¹U (lower triangle)
};

// Solves (A + U Uᵀ)·α = Y, with A factorized in `chol` and Uᵀ = `ut` (m × n):
// α = A⁻¹(Y − Uβ), (I + UᵀA⁻¹U)·β = UᵀA⁻¹Y. The capacitance matrix is formed
// block column by block column (A⁻¹U_b, then Uᵀ·A⁻¹U_b, lower part), so A⁻¹U
// is never stored: memory n·16 per thread on top of U.
Woodbury woodbury_solve(const detail::SparseCholesky& chol, const Matrix& ut, const MatrixCRef& y) {
  Woodbury out;
  const Index m = ut.rows();
  const Index k = y.cols();
  Matrix cap = Matrix::Zero(m, m);
  const Index blocks = (m + kCapacitanceBlock - 1) / kCapacitanceBlock;
  bool failed = false;
  {
    const detail::SingleThreadedBlas one_thread;
#pragma omp parallel
    {
      Matrix w;
#pragma omp for schedule(dynamic, 1)
      for (Index b = 0; b < blocks; ++b) {
        const Index b0 = b * kCapacitanceBlock;
        const Index c = std::min(kCapacitanceBlock, m - b0);
        w = ut.middleRows(b0, c).transpose();
        if (!chol.solve_block_in_place(w)) {
#pragma omp atomic write
          failed = true;
          continue;
        }
        cap.block(b0, b0, m - b0, c).noalias() = ut.middleRows(b0, m - b0) * w;
      }
    }
  }
  if (failed || !cap.allFinite()) {
    out.status = Status::NumericalIssue;
    out.message = "the sparse solves of the Woodbury capacitance matrix failed: increase lambda";
    return out;
  }
  cap.diagonal().array() += 1.0;
  const CholeskyInfo info = cholesky_in_place(cap, CholeskyBackend::Tiled);
  if (info.status != Status::Successful) {
    out.status = Status::NotPositiveDefinite;
    out.message = "the Woodbury capacitance matrix I + U^T A^-1 U is not positive definite: increase lambda";
    return out;
  }
  out.capacitance = cap.triangularView<Eigen::Lower>();
  Matrix z = y;
  chol.solve_in_place(z);
  Matrix beta = Matrix::Zero(m, k);
  detail::add_product_nn(beta, ut, z, 1.0);  // Uᵀ A⁻¹ Y
  cholesky_solve_in_place(cap, beta);
  out.alpha = y;
  beta = -beta;
  detail::add_product_tn(out.alpha, ut, beta);  // Y − U β
  chol.solve_in_place(out.alpha);
  out.ut_alpha = Matrix::Zero(m, k);
  detail::add_product_nn(out.ut_alpha, ut, out.alpha, 1.0);
  if (!out.alpha.allFinite() || !out.ut_alpha.allFinite()) {
    out.status = Status::NumericalIssue;
    out.message = "non-finite sparse + low-rank coefficients: increase lambda";
    return out;
  }
  out.status = Status::Successful;
  return out;
}

void fill_stats(SparseLowRankStats& st, const SparseSymmetric& s, const detail::SparseCholesky& chol, Index m) {
  st.samples = s.n;
  st.rank = m;
  st.nnz = s.nnz();
  st.neighbours = s.n > 0 ? (2.0 * static_cast<double>(s.nnz()) - static_cast<double>(s.n)) / static_cast<double>(s.n) : 0.0;
  st.factor_nnz = chol.factor_nnz();
  st.fill = s.nnz() > 0 ? st.factor_nnz / static_cast<double>(s.nnz()) : 0.0;
  st.factor_flops = chol.factor_flops();
  st.supernodal = chol.supernodal();
  st.ordering = chol.ordering();
  st.basis_bytes = 8.0 * static_cast<double>(s.n) * static_cast<double>(m);
  st.sparse_bytes = s.bytes();
}

void check_radii(const std::vector<double>& radii) {
  if (radii.empty()) throw_invalid("taper radii", ">= 1 value", "none");
  for (double r : radii) {
    if (!(r > 0.0) || !std::isfinite(r)) throw_invalid("taper radius", "a finite value > 0", format_value(r));
  }
}

}  // namespace

// ---- the taper ----

double WendlandTaper::of_squared_distance(double squared_distance) const {
  const double rho = std::sqrt(squared_distance) / radius;
  if (!(rho < 1.0)) return 0.0;
  const double l = exponent();
  const double u = 1.0 - rho;
  switch (smoothness) {
    case 0: return integer_power(u, exponent());
    case 1: return integer_power(u, exponent() + 1) * ((l + 1.0) * rho + 1.0);
    default: return integer_power(u, exponent() + 2) * (((l * l + 4.0 * l + 3.0) * rho + (3.0 * l + 6.0)) * rho + 3.0) / 3.0;
  }
}

bool WendlandTaper::is_valid(std::string* why) const {
  if (!(radius > 0.0) || !std::isfinite(radius)) {
    if (why != nullptr) *why = "taper radius: expected a finite value > 0, got " + format_value(radius);
    return false;
  }
  if (dimension < 1) {
    if (why != nullptr) *why = "taper dimension: expected >= 1, got " + std::to_string(dimension);
    return false;
  }
  if (smoothness < 0 || smoothness > 2) {
    if (why != nullptr) *why = "taper smoothness: expected 0, 1 or 2, got " + std::to_string(smoothness);
    return false;
  }
  return true;
}

void WendlandTaper::validate() const { throw_unless_valid(*this); }

const char* to_string(SparseFactorization mode) {
  switch (mode) {
    case SparseFactorization::Auto: return "auto";
    case SparseFactorization::Simplicial: return "simplicial";
    case SparseFactorization::Supernodal: return "supernodal";
  }
  return "unknown";
}

SparseFactorization parse_sparse_factorization(std::string_view name) {
  for (auto m : {SparseFactorization::Auto, SparseFactorization::Simplicial, SparseFactorization::Supernodal}) {
    if (name == to_string(m)) return m;
  }
  throw_invalid("sparse factorization", "one of auto, simplicial, supernodal", "'" + std::string(name) + "'");
}

bool SparseLowRankOptions::is_valid(std::string* why) const {
  if (rank < 1) {
    if (why != nullptr) *why = "rank: expected >= 1, got " + std::to_string(rank);
    return false;
  }
  return settings_valid(*this, why);
}

void SparseLowRankOptions::validate() const { throw_unless_valid(*this); }

// ---- the fit ----

namespace {

// The fit's solves: one factorization of S + λI per distinct λ (the joints
// sharing a λ solved together), α into `fit.alpha` and Uᵀα into `ut_alpha`;
// times and counts into `fit.stats`; with `keep_variance` each λ's factors
// into `fit.variance`. A failure's message is in `fit.message`.
Status solve_per_lambda(detail::SparseCholesky& chol, const SparseSymmetric& s, const Matrix& ut,
                        const MatrixCRef& targets, const std::vector<double>& lam, bool keep_variance,
                        SparseLowRankFit& fit, Matrix& ut_alpha) {
  SparseLowRankStats& st = fit.stats;
  const Index k = targets.cols();
  fit.alpha.resize(s.n, k);
  ut_alpha.resize(ut.rows(), k);
  std::vector<bool> done(lam.size(), false);
  for (std::size_t j = 0; j < lam.size(); ++j) {
    if (done[j]) continue;
    std::vector<Index> cols;
    for (std::size_t c = j; c < lam.size(); ++c) {
      if (!done[c] && lam[c] == lam[j]) cols.push_back(static_cast<Index>(c));
    }
    auto t = Clock::now();
    const Status status = chol.factorize(s, lam[j], &fit.message);
    st.factor_seconds += seconds_since(t);
    ++st.factorizations;
    if (status != Status::Successful) return status;
    t = Clock::now();
    const Woodbury w = woodbury_solve(chol, ut, targets(Eigen::all, cols));
    st.solve_seconds += seconds_since(t);
    if (w.status != Status::Successful) {
      fit.message = w.message + " (lambda = " + format_value(lam[j]) + ")";
      return w.status;
    }
    for (std::size_t c = 0; c < cols.size(); ++c) {
      fit.alpha.col(cols[c]) = w.alpha.col(static_cast<Index>(c));
      ut_alpha.col(cols[c]) = w.ut_alpha.col(static_cast<Index>(c));
      done[static_cast<std::size_t>(cols[c])] = true;
    }
    if (keep_variance) {
      fit.variance.lambdas.push_back(lam[j]);
      fit.variance.factors.push_back(w.capacitance);
      fit.variance.sparse.push_back(chol.export_factor());
    }
  }
  return Status::Successful;
}

// The prediction's weights, in place: w = L⁻ᵀ Uᵀα and the residual basis
// g_j = L⁻ᵀ b_j, solved over fixed chunks of columns (Eigen's
// single-threaded triangular solve). False when either is not finite.
bool prediction_weights(const Matrix& l, Matrix& ut_alpha, Matrix& ut) {
  const auto lt = l.triangularView<Eigen::Lower>().transpose();
  lt.solveInPlace(ut_alpha);
  const Index n = ut.cols();
  const Index chunks = (n + 511) / 512;
#pragma omp parallel for schedule(dynamic, 1) if (chunks > 1)
  for (Index c = 0; c < chunks; ++c) {
    auto cols = ut.middleCols(c * 512, std::min<Index>(512, n - c * 512));
    lt.solveInPlace(cols);
  }
  return ut_alpha.allFinite() && ut.allFinite();
}

}  // namespace

SparseLowRankFit fit_sparse_lowrank_with_centres(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                                 const std::vector<double>& lambda, const std::vector<Index>& centres,
                                                 double taper_radius, const SparseLowRankOptions& options) {
  // The stages reported to a progress hook: basis, neighbours, residuals, analysis, factorizations and solves.
  constexpr Index kStages = 5;
  const auto start = Clock::now();
  validate_solver_options(options);
  check_taper_radius(taper_radius);
  detail::check_training_targets(train, targets);
  const std::vector<double> lam = expand_lambda(lambda, targets.cols());
  SparseLowRankFit fit;
  fit.centres = centres;
  fit.taper = {taper_radius, static_cast<int>(train.features.cols()), options.taper_smoothness};
  fit.taper.dimension = std::max(fit.taper.dimension, 1);
  SparseLowRankStats& st = fit.stats;

  auto t = Clock::now();
  LowRank lr = low_rank_basis(kernel, train, centres, options);
  st.basis_seconds = seconds_since(t);
  detail::progress_step(1, kStages);
  if (lr.chol.status != Status::Successful) {
    fit.status = lr.chol.status;
    fit.message = lr.chol.message;
    return fit;
  }
  fit.jitter = lr.chol.jitter;
  const auto m = static_cast<Index>(centres.size());

  t = Clock::now();
  const RadiusNeighbours index(train);
  SparseSymmetric s;
  Status status = neighbour_pattern(train, index, taper_radius, options, s, &st.neighbour_search, &fit.message);
  st.neighbour_seconds = seconds_since(t);
  detail::progress_step(2, kStages);
  if (status != Status::Successful) {
    fit.status = status;
    return fit;
  }
  t = Clock::now();
  fill_residuals(kernel, train, lr.ut, s, &fit.taper, nullptr);
  st.assembly_seconds = seconds_since(t);
  detail::progress_step(3, kStages);

  t = Clock::now();
  detail::SparseCholesky chol;
  status = analyse(chol, s, options, nullptr, &fit.message);
  st.analysis_seconds = seconds_since(t);
  fill_stats(st, s, chol, m);
  detail::progress_step(4, kStages);
  if (status != Status::Successful) {
    fit.status = status;
    return fit;
  }

  Matrix ut_alpha;
  status = solve_per_lambda(chol, s, lr.ut, targets, lam, options.keep_variance, fit, ut_alpha);
  if (status != Status::Successful) {
    fit.status = status;
    fit.alpha.resize(0, 0);
    return fit;
  }
  st.factor_bytes = chol.peak_bytes();
  detail::progress_step(5, kStages);
  fit.target_quadratic = (targets.array() * fit.alpha.array()).colwise().sum().transpose();
  if (options.keep_variance) fit.variance.prior = lr.chol.l.triangularView<Eigen::Lower>();
  if (!prediction_weights(lr.chol.l, ut_alpha, lr.ut)) {
    fit.status = Status::NumericalIssue;
    fit.message = "non-finite low-rank weights: increase lambda or use fewer centres";
    fit.alpha.resize(0, 0);
    return fit;
  }
  fit.centre_weights = std::move(ut_alpha);
  fit.residual_basis = std::move(lr.ut);
  st.total_seconds = seconds_since(start);
  fit.status = Status::Successful;
  return fit;
}

SparseLowRankFit fit_sparse_lowrank(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                    const std::vector<double>& lambda, double taper_radius,
                                    const SparseLowRankOptions& options) {
  const auto start = Clock::now();
  options.validate();
  check_taper_radius(taper_radius);
  detail::check_training_targets(train, targets);
  const std::vector<double> lam = expand_lambda(lambda, targets.cols());
  const std::vector<Index> centres =
      detail::choose_centres(kernel, train, options.rank, options.centres, lam, options.tiles);
  const double centre_seconds = seconds_since(start);
  SparseLowRankFit fit = fit_sparse_lowrank_with_centres(kernel, train, targets, lam, centres, taper_radius, options);
  fit.stats.centre_seconds = centre_seconds;
  fit.stats.total_seconds = seconds_since(start);
  return fit;
}

// ---- prediction ----

namespace {

// Walks the test points by fixed blocks of kPredictBlock rows, in parallel
// over the blocks: per block K(test rows, centres) (rows × m), then per row
// its neighbours j within the taper radius and the tapered residual kernel
// values T(x, x_j)·(k(x, x_j) − k_m(x)ᵀg_j). Each thread gets its own
// worker from `make_worker()`: worker.block(r0, km) once per block, then
// worker.row(r0, i, found, residual) for each of its rows.
template <class MakeWorker>
void for_each_tapered_row(const Kernel& kernel, const WendlandTaper& taper, const PointSet& centres,
                          const PointSet& train, const RadiusNeighbours& neighbours, const MatrixCRef& residual_basis,
                          const PointSet& test, MakeWorker&& make_worker) {
  const Index m = centres.size();
  const Index d = train.features.cols();
  const Index nt = test.size();
  const Index blocks = (nt + kPredictBlock - 1) / kPredictBlock;
  const NeighbourStrategy strategy =
      neighbours.scan_is_cheaper(test, taper.radius, 16.0) ? NeighbourStrategy::Scan : NeighbourStrategy::Tree;
  kernel.visit([&](const auto& kern) {
#pragma omp parallel
    {
      auto worker = make_worker();
      Matrix km;  // block × m: k(x, c)
      std::vector<std::vector<Index>> lists;
      PointSet gathered;
      std::vector<double> kv, residual;
      Vector kx(m);
#pragma omp for schedule(dynamic, 1)
      for (Index b = 0; b < blocks; ++b) {
        const Index r0 = b * kPredictBlock;
        const Index rows = std::min(kPredictBlock, nt - r0);
        km.resize(rows, m);
        for (Index c0 = 0; c0 < m; c0 += kCentreTile) {
          const Index c1 = std::min(m, c0 + kCentreTile);
          kern.tile(test, r0, r0 + rows, centres, c0, c1, km.data() + c0 * rows, rows);
        }
        worker.block(r0, km);
        neighbours.find_block(test, r0, r0 + rows, taper.radius, lists, strategy);
        for (Index i = 0; i < rows; ++i) {
          const std::vector<Index>& found = lists[static_cast<std::size_t>(i)];
          const auto cnt = static_cast<Index>(found.size());
          residual.resize(static_cast<std::size_t>(cnt));
          if (cnt > 0) {
            gathered.features.resize(cnt, d);
            for (Index t = 0; t < cnt; ++t) gathered.features.row(t) = train.features.row(found[static_cast<std::size_t>(t)]);
            kv.resize(static_cast<std::size_t>(cnt));
            kern.tile(test, r0 + i, r0 + i + 1, gathered, 0, cnt, kv.data(), 1);
            kx = km.row(i).transpose();
            for (Index t = 0; t < cnt; ++t) {
              const Index j = found[static_cast<std::size_t>(t)];
              const double taper_ij = taper.of_squared_distance(squared_distance(test, r0 + i, train, j));
              residual[static_cast<std::size_t>(t)] = taper_ij * (kv[static_cast<std::size_t>(t)] - kx.dot(residual_basis.col(j)));
            }
          }
          worker.row(r0, i, found, residual);
        }
      }
    }
  });
}

// The checks of the sizes predict_sparse_lowrank and sparse_lowrank_variance share.
void check_expansion(const WendlandTaper& taper, const PointSet& centres, const PointSet& train,
                     const RadiusNeighbours& neighbours, const MatrixCRef& residual_basis, const PointSet& test,
                     const TileOptions& tiles) {
  taper.validate();
  tiles.validate();
  const Index m = centres.size();
  const Index n = train.size();
  const Index d = train.features.cols();
  if (residual_basis.rows() != m || residual_basis.cols() != n) {
    throw_invalid("residual basis", std::to_string(m) + " x " + std::to_string(n),
                  std::to_string(residual_basis.rows()) + " x " + std::to_string(residual_basis.cols()));
  }
  if (neighbours.size() != n || neighbours.dimension() != d) {
    throw_invalid("neighbour index", "over the " + std::to_string(n) + " training points",
                  std::to_string(neighbours.size()) + " points");
  }
  if (test.features.cols() != d || centres.features.cols() != d) {
    throw_invalid("prepared point widths", std::to_string(d), std::to_string(test.features.cols()));
  }
}

}  // namespace

Matrix predict_sparse_lowrank(const Kernel& kernel, const WendlandTaper& taper, const PointSet& centres,
                              const MatrixCRef& centre_weights, const PointSet& train,
                              const RadiusNeighbours& neighbours, const MatrixCRef& alpha,
                              const MatrixCRef& residual_basis, const PointSet& test, const TileOptions& tiles) {
  check_expansion(taper, centres, train, neighbours, residual_basis, test, tiles);
  const Index m = centres.size();
  const Index k = alpha.cols();
  if (centre_weights.rows() != m || centre_weights.cols() != k) {
    throw_invalid("centre weights", std::to_string(m) + " x " + std::to_string(k),
                  std::to_string(centre_weights.rows()) + " x " + std::to_string(centre_weights.cols()));
  }
  if (alpha.rows() != train.size()) throw_invalid("coefficients rows", std::to_string(train.size()), std::to_string(alpha.rows()));
  Matrix out(test.size(), k);
  struct Worker {
    Matrix& out;
    const MatrixCRef& weights;
    const MatrixCRef& alpha;
    Vector acc;
    void block(Index r0, const Matrix& km) { out.middleRows(r0, km.rows()).noalias() = km * weights; }
    void row(Index r0, Index i, const std::vector<Index>& found, const std::vector<double>& residual) {
      if (found.empty()) return;
      acc.setZero();
      for (std::size_t t = 0; t < found.size(); ++t) acc += residual[t] * alpha.row(found[t]).transpose();
      out.row(r0 + i) += acc.transpose();
    }
  };
  for_each_tapered_row(kernel, taper, centres, train, neighbours, residual_basis, test,
                       [&] { return Worker{out, centre_weights, alpha, Vector(k)}; });
  return out;
}

Matrix sparse_lowrank_variance(const Kernel& kernel, const WendlandTaper& taper, const PointSet& centres,
                               const PointSet& train, const RadiusNeighbours& neighbours,
                               const MatrixCRef& residual_basis, const VarianceFactors& factors, const PointSet& test,
                               Vector& prior, const TileOptions& tiles) {
  check_expansion(taper, centres, train, neighbours, residual_basis, test, tiles);
  const Index m = centres.size();
  const Index n = train.size();
  const auto L = static_cast<Index>(factors.lambdas.size());
  if (factors.prior.rows() != m || static_cast<Index>(factors.factors.size()) != L ||
      static_cast<Index>(factors.sparse.size()) != L) {
    throw_invalid("variance factors", "a prior factor of " + std::to_string(m) + " rows and a dense and a sparse factor per lambda",
                  std::to_string(factors.prior.rows()) + " rows, " + std::to_string(factors.factors.size()) + " and " +
                      std::to_string(factors.sparse.size()) + " factors");
  }
  Matrix u(test.size(), L);
  prior.resize(test.size());
  // Per row, with b = L⁻¹k_m(x) and s the tapered residual row (nonzero at
  // the neighbours): v/s² = (k(x,x) − ‖b‖²) − ‖L_A⁻¹P s‖² + ‖R⁻¹(b − Lᵀ·G·A⁻¹s)‖².
  struct Worker {
    const Kernel& kernel;
    const PointSet& test;
    const MatrixCRef& basis;
    const VarianceFactors& f;
    Matrix& u;
    Vector& prior;
    Matrix b;
    Vector s, y, z, h, a;
    void block(Index, const Matrix& km) {
      b = km.transpose();
      f.prior.triangularView<Eigen::Lower>().solveInPlace(b);
    }
    void row(Index r0, Index i, const std::vector<Index>& found, const std::vector<double>& residual) {
      const double kxx = kernel.diagonal(test, r0 + i);
      prior[r0 + i] = kxx;
      const double low_rank = kxx - b.col(i).squaredNorm();
      for (std::size_t t = 0; t < found.size(); ++t) s[found[t]] = residual[t];
      for (std::size_t l = 0; l < f.lambdas.size(); ++l) {
        const SparseFactor& sf = f.sparse[l];
        const double sparse = sf.forward_norm2(s.data(), y.data());
        sf.backward(y.data(), z.data());
        h.noalias() = basis * z;
        a = b.col(i);
        a.noalias() -= f.prior.triangularView<Eigen::Lower>().transpose() * h;
        f.factors[l].triangularView<Eigen::Lower>().solveInPlace(a);
        u(r0 + i, static_cast<Index>(l)) = (low_rank - sparse) + a.squaredNorm();
      }
      for (Index j : found) s[j] = 0.0;
    }
  };
  for_each_tapered_row(kernel, taper, centres, train, neighbours, residual_basis, test, [&] {
    return Worker{kernel, test, residual_basis, factors, u, prior, Matrix(), Vector::Zero(n), Vector(n), Vector(n),
                  Vector(m), Vector(m)};
  });
  return u;
}

// ---- cross-validation ----

namespace {

// Which samples each fold trains and validates on, in index order, and each
// sample's row among its own fold's validation samples.
struct FoldLayout {
  std::vector<std::vector<Index>> train, valid;
  std::vector<Index> valid_row;
};

FoldLayout fold_layout(const std::vector<int>& folds, int F) {
  const auto n = static_cast<Index>(folds.size());
  FoldLayout layout;
  layout.train.resize(static_cast<std::size_t>(F));
  layout.valid.resize(static_cast<std::size_t>(F));
  layout.valid_row.resize(static_cast<std::size_t>(n));
  for (int f = 0; f < F; ++f) {
    for (Index i = 0; i < n; ++i) {
      (folds[static_cast<std::size_t>(i)] == f ? layout.valid : layout.train)[static_cast<std::size_t>(f)].push_back(i);
    }
  }
  std::vector<Index> count(static_cast<std::size_t>(F), 0);
  for (Index i = 0; i < n; ++i) {
    layout.valid_row[static_cast<std::size_t>(i)] = count[static_cast<std::size_t>(folds[static_cast<std::size_t>(i)])]++;
  }
  return layout;
}

// Each sample's position among the training samples `train` (−1 for the others).
std::vector<Index> train_positions(const std::vector<Index>& train, Index n) {
  std::vector<Index> position(static_cast<std::size_t>(n), -1);
  for (std::size_t t = 0; t < train.size(); ++t) position[static_cast<std::size_t>(train[t])] = static_cast<Index>(t);
  return position;
}

// The whole pattern's fill-reducing ordering restricted to fold f's training
// samples and renumbered among them: a principal submatrix inherits the
// ordering with no more fill, so the fold needs no ordering of its own.
std::vector<std::int64_t> restricted_ordering(const std::vector<std::int64_t>& perm, const std::vector<int>& folds, int f,
                                              const std::vector<Index>& train_position) {
  std::vector<std::int64_t> perm_f;
  perm_f.reserve(perm.size());
  for (std::int64_t p : perm) {
    if (folds[static_cast<std::size_t>(p)] != f) perm_f.push_back(train_position[static_cast<std::size_t>(p)]);
  }
  return perm_f;
}

// Fold f's validation predictions from its solve `w`: the low-rank part
// b_vᵀ(U_Rᵀα) plus the off-diagonal block S(V, R)·α of the same sparse
// residual, plus the training targets' offset.
Matrix validation_prediction(const SparseSymmetric& s, const std::vector<int>& folds, int f, const FoldLayout& layout,
                             const std::vector<Index>& train_position, const Matrix& ut_v, const Woodbury& w,
                             const Vector& offset) {
  Matrix pred = Matrix::Zero(static_cast<Index>(layout.valid[static_cast<std::size_t>(f)].size()), w.alpha.cols());
  detail::add_product_tn(pred, ut_v, w.ut_alpha);
  for (Index j = 0; j < s.n; ++j) {
    const bool j_valid = folds[static_cast<std::size_t>(j)] == f;
    for (auto p = static_cast<std::size_t>(s.col_ptr[static_cast<std::size_t>(j)]);
         p < static_cast<std::size_t>(s.col_ptr[static_cast<std::size_t>(j) + 1]); ++p) {
      const Index i = s.row[p];
      const bool i_valid = folds[static_cast<std::size_t>(i)] == f;
      if (i_valid == j_valid) continue;  // both in the system, or both validated
      const Index v = i_valid ? i : j;
      const Index r = i_valid ? j : i;
      pred.row(layout.valid_row[static_cast<std::size_t>(v)]) +=
          s.value[p] * w.alpha.row(train_position[static_cast<std::size_t>(r)]);
    }
  }
  pred.rowwise() += offset.transpose();
  return pred;
}

// What one (radius, fold) needs besides the fold: the data, the low-rank
// basis, the tapered residual of the whole set and its ordering.
struct RadiusSystem {
  const MatrixCRef& targets;
  const Matrix& ut;
  const SparseSymmetric& s;
  const std::vector<std::int64_t>& perm;
  const std::vector<int>& folds;
  const FoldLayout& layout;
  const SparseLowRankOptions& options;
  bool center_targets;
};

// Fold f's validation errors for every λ into `mse` (λ × outputs; +inf where
// a system fails), fitted on its training samples' principal submatrix.
void fold_errors(const RadiusSystem& sys, int f, const std::vector<double>& lambdas, Matrix& mse,
                 SparseLowRankCvErrors& out) {
  const auto& R = sys.layout.train[static_cast<std::size_t>(f)];
  const auto& V = sys.layout.valid[static_cast<std::size_t>(f)];
  const SparseSymmetric sf = detail::principal_submatrix(sys.s, R);
  const std::vector<Index> train_position = train_positions(R, sys.s.n);
  const std::vector<std::int64_t> perm_f = restricted_ordering(sys.perm, sys.folds, f, train_position);
  detail::SparseCholesky chol;
  std::string message;
  Status st = analyse(chol, sf, sys.options, &perm_f, &message);
  ++out.analyses;
  if (st != Status::Successful) {
    mse.setConstant(kInf);
    out.failures += static_cast<int>(lambdas.size());
    out.message = message;
    return;
  }
  const Matrix ut_r = sys.ut(Eigen::all, R);
  const Matrix ut_v = sys.ut(Eigen::all, V);
  Matrix y_r = sys.targets(R, Eigen::all);
  const Matrix y_v = sys.targets(V, Eigen::all);
  Vector offset = Vector::Zero(sys.targets.cols());
  if (sys.center_targets) {
    offset = y_r.colwise().mean().transpose();
    y_r.rowwise() -= offset.transpose();
  }
  for (std::size_t l = 0; l < lambdas.size(); ++l) {
    st = chol.factorize(sf, lambdas[l], &message);
    ++out.factorizations;
    Woodbury w;
    if (st == Status::Successful) w = woodbury_solve(chol, ut_r, y_r);
    if (st != Status::Successful || w.status != Status::Successful) {
      mse.row(static_cast<Index>(l)).setConstant(kInf);
      ++out.failures;
      out.message = st != Status::Successful ? message : w.message;
      continue;
    }
    const Matrix pred = validation_prediction(sys.s, sys.folds, f, sys.layout, train_position, ut_v, w, offset);
    mse.row(static_cast<Index>(l)) = (y_v - pred).array().square().colwise().mean();
  }
}

}  // namespace

SparseLowRankCvErrors sparse_lowrank_cv_errors_with_centres(const Kernel& kernel, const PointSet& train,
                                                            const MatrixCRef& targets, const std::vector<int>& folds,
                                                            const std::vector<double>& lambdas,
                                                            const std::vector<double>& radii,
                                                            const std::vector<Index>& centres,
                                                            const SparseLowRankOptions& options, bool center_targets) {
  validate_solver_options(options);
  detail::check_training_targets(train, targets);
  if (lambdas.empty()) throw_invalid("lambdas", ">= 1 value", "none");
  expand_lambda(lambdas, static_cast<Index>(lambdas.size()));
  check_radii(radii);
  const int F = detail::check_folds(folds, train.size());
  const Index n = train.size();
  const Index k = targets.cols();
  SparseLowRankCvErrors out;
  out.centres = centres;
  out.radii = radii;

  const LowRank lr = low_rank_basis(kernel, train, centres, options);
  if (lr.chol.status != Status::Successful) {
    out.status = lr.chol.status;
    out.message = lr.chol.message;
    return out;
  }
  out.jitter = lr.chol.jitter;
  const auto m = static_cast<Index>(centres.size());

  // The residual entries within the largest radius, once.
  const double r_max = *std::max_element(radii.begin(), radii.end());
  const RadiusNeighbours index(train);
  SparseSymmetric residual;
  std::string strategy;
  Status pattern = neighbour_pattern(train, index, r_max, options, residual, &strategy, &out.message);
  if (pattern != Status::Successful) {
    out.status = pattern;
    return out;
  }
  std::vector<double> squared;
  fill_residuals(kernel, train, lr.ut, residual, nullptr, &squared);

  const FoldLayout layout = fold_layout(folds, F);
  out.mse.assign(radii.size(), std::vector<Matrix>(static_cast<std::size_t>(F), Matrix::Zero(static_cast<Index>(lambdas.size()), k)));
  out.mean_mse.assign(radii.size(), Matrix::Zero(static_cast<Index>(lambdas.size()), k));
  out.stats.resize(radii.size());
  for (std::size_t ri = 0; ri < radii.size(); ++ri) {
    // The radius's tapered residual and its ordering, once for all folds.
    const WendlandTaper taper{radii[ri], std::max(1, static_cast<int>(train.features.cols())), options.taper_smoothness};
    const SparseSymmetric s = taper_residuals(residual, squared, taper);
    detail::SparseCholesky full;
    std::string message;
    const Status st = analyse(full, s, options, nullptr, &message);
    ++out.analyses;
    fill_stats(out.stats[ri], s, full, m);
    if (st != Status::Successful) {
      for (int f = 0; f < F; ++f) out.mse[ri][static_cast<std::size_t>(f)].setConstant(kInf);
      out.mean_mse[ri].setConstant(kInf);
      out.failures += F * static_cast<int>(lambdas.size());
      out.message = message;
      continue;
    }
    const std::vector<std::int64_t> perm = full.permutation();
    const RadiusSystem sys{targets, lr.ut, s, perm, folds, layout, options, center_targets};
    for (int f = 0; f < F; ++f) fold_errors(sys, f, lambdas, out.mse[ri][static_cast<std::size_t>(f)], out);
    for (int f = 0; f < F; ++f) {
      out.mean_mse[ri] += static_cast<double>(layout.valid[static_cast<std::size_t>(f)].size()) * out.mse[ri][static_cast<std::size_t>(f)];
    }
    out.mean_mse[ri] /= static_cast<double>(n);
  }
  out.status = Status::Successful;
  if (out.failures > 0 && !out.message.empty()) {
    out.message = std::to_string(out.failures) + " (radius, fold, lambda) systems failed; last: " + out.message;
  }
  return out;
}

SparseLowRankCvErrors sparse_lowrank_cv_errors(const Kernel& kernel, const PointSet& train, const MatrixCRef& targets,
                                               const std::vector<int>& folds, const std::vector<double>& lambdas,
                                               const std::vector<double>& radii, const SparseLowRankOptions& options,
                                               bool center_targets) {
  options.validate();
  detail::check_training_targets(train, targets);
  if (lambdas.empty()) throw_invalid("lambdas", ">= 1 value", "none");
  expand_lambda(lambdas, static_cast<Index>(lambdas.size()));
  check_radii(radii);
  detail::check_folds(folds, train.size());
  return sparse_lowrank_cv_errors_with_centres(
      kernel, train, targets, folds, lambdas, radii,
      detail::choose_centres(kernel, train, options.rank, options.centres, lambdas, options.tiles), options,
      center_targets);
}

// ---- private access for tests and benchmarks ----

SparseSymmetric detail::tapered_residual(const Kernel& kernel, const PointSet& train, const std::vector<Index>& centres,
                                         double taper_radius, const SparseLowRankOptions& options) {
  validate_solver_options(options);
  check_taper_radius(taper_radius);
  const LowRank lr = low_rank_basis(kernel, train, centres, options);
  if (lr.chol.status != Status::Successful) throw InvalidArgument("tapered_residual: " + lr.chol.message);
  const WendlandTaper taper{taper_radius, std::max(1, static_cast<int>(train.features.cols())), options.taper_smoothness};
  const RadiusNeighbours index(train);
  SparseSymmetric s;
  std::string message;
  if (neighbour_pattern(train, index, taper_radius, options, s, nullptr, &message) != Status::Successful) {
    throw InvalidArgument("tapered_residual: " + message);
  }
  fill_residuals(kernel, train, lr.ut, s, &taper, nullptr);
  return s;
}

// ---- kernel error and radii ----

double sparse_lowrank_kernel_error(const Kernel& kernel, const PointSet& centres, const PointSet& sample,
                                   const WendlandTaper& taper, const TileOptions& tiles) {
  taper.validate();
  if (sample.size() < 1) throw_invalid("sample", ">= 1 point", "0");
  if (centres.size() < 1) throw_invalid("centres", ">= 1 point", "0");
  const Matrix kss = gram_symmetric(kernel, sample, tiles);
  Matrix kmm(centres.size(), centres.size());
  gram_symmetric_into(kernel, centres, kmm, false, tiles);
  const detail::JitteredCholesky chol = detail::factor_with_jitter(kmm);
  if (chol.status != Status::Successful) return std::nan("");
  Matrix b = gram_cross(kernel, sample, centres, tiles);
  detail::solve_right_lower_transposed(chol.l, b);
  const Matrix residual = kss - b * b.transpose();
  double err = 0.0;
  for (Index j = 0; j < sample.size(); ++j) {
    for (Index i = 0; i < sample.size(); ++i) {
      const double e = (1.0 - taper.of_squared_distance(squared_distance(sample, i, sample, j))) * residual(i, j);
      err += e * e;
    }
  }
  return std::sqrt(err) / kss.norm();
}

std::vector<double> taper_radii_for_neighbours(const PointSet& points, const std::vector<double>& neighbours) {
  const Index n = points.size();
  if (n < 1) throw_invalid("points", ">= 1", "0");
  for (double c : neighbours) {
    if (!(c >= 1.0) || !std::isfinite(c)) throw_invalid("neighbour count", "a finite value >= 1", format_value(c));
  }
  const Index s = std::min<Index>(n, 256);
  Rng rng(0x746170657200ULL);  // fixed: the default grid must not depend on any user seed
  std::vector<Index> sample = random_permutation(n, rng);
  sample.resize(static_cast<std::size_t>(s));
  std::vector<double> d2(static_cast<std::size_t>(s * n));
#pragma omp parallel for schedule(static)
  for (Index a = 0; a < s; ++a) {
    for (Index j = 0; j < n; ++j) d2[static_cast<std::size_t>(a * n + j)] = squared_distance(points, sample[static_cast<std::size_t>(a)], points, j);
  }
  std::sort(d2.begin(), d2.end());
  std::vector<double> radii;
  for (double c : neighbours) {
    // A fraction c/n of all distances lies within the radius: about c points per sample.
    const double q = std::min(1.0, c / static_cast<double>(n));
    const auto at = std::min<std::size_t>(d2.size() - 1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(d2.size()))) - (q > 0 ? 1 : 0));
    double r = std::sqrt(d2[at]);
    r = std::nextafter(r, kInf);  // strictly inside: d < r
    if (!(r > 0.0)) r = std::numeric_limits<double>::min();
    radii.push_back(r);
  }
  return radii;
}

}  // namespace dynkern
