#include "solvers/lowrank_detail.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <cstdint>

#include "distributed/scalapack.hpp"
#include "dynkern/core/resources.hpp"
#include "dynkern/solvers/cholesky.hpp"
#include "solvers/products.hpp"

namespace dynkern::detail {

namespace {

using Block = Eigen::Map<Matrix, 0, Eigen::OuterStride<>>;
using ConstBlock = Eigen::Map<const Matrix, 0, Eigen::OuterStride<>>;


}  // namespace

void check_training_targets(const PointSet& train, const MatrixCRef& targets) {
  const Index n = train.size();
  if (n < 1) throw_invalid("training set", ">= 1 sample", "0");
  if (targets.rows() != n) throw_invalid("targets rows", std::to_string(n), std::to_string(targets.rows()));
  if (targets.cols() < 1) throw_invalid("targets columns", ">= 1", "0");
  if (!targets.allFinite()) throw_invalid("targets", "finite values", "NaN or Inf");
}

void solve_right_lower_transposed(const MatrixCRef& l, MatrixRef b) {
  if (l.rows() != l.cols() || b.cols() != l.rows()) {
    throw_invalid("triangular solve sizes", "L m x m and B r x m",
                  "L " + std::to_string(l.rows()) + " x " + std::to_string(l.cols()) + ", B " +
                      std::to_string(b.rows()) + " x " + std::to_string(b.cols()));
  }
  const Index r = b.rows();
  if (r == 0 || b.cols() == 0) return;
  const Index tasks = (r + kRowChunk - 1) / kRowChunk;
#pragma omp parallel for schedule(dynamic, 1) if (tasks > 1)
  for (Index t = 0; t < tasks; ++t) {
    const Index r0 = t * kRowChunk;
    auto rows = b.middleRows(r0, std::min(kRowChunk, r - r0));
    l.triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(rows);
  }
}

JitteredCholesky factor_with_jitter(const MatrixCRef& k) {
  JitteredCholesky out;
  const Index m = k.rows();
  if (m != k.cols() || m < 1) throw_invalid("K_mm", "a square matrix with m >= 1", std::to_string(m));
  const Vector diag = k.diagonal();
  if (!diag.allFinite() || !(diag.array() > 0.0).all()) {
    out.status = Status::NumericalIssue;
    out.message = "the kernel matrix of the centres has non-positive or non-finite diagonal entries";
    return out;
  }
  const double max_diag = diag.maxCoeff();
  const double mean_diag = diag.mean();
  const double tau = static_cast<double>(m) * std::numeric_limits<double>::epsilon() * max_diag;
  const double limit = 1e-2 * mean_diag;
  out.l.resize(m, m);
  for (double eps = 0.0;; eps = (eps == 0.0 ? tau : 10.0 * eps)) {
    if (eps > limit) break;
    out.l.triangularView<Eigen::Lower>() = k.triangularView<Eigen::Lower>();
    out.l.diagonal().array() += eps;
    const CholeskyInfo info = cholesky_in_place(out.l, CholeskyBackend::Tiled);
    if (info.status != Status::Successful) continue;
    if ((out.l.diagonal().array().square() >= tau).all()) {
      out.status = Status::Successful;
      out.jitter = eps;
      return out;
    }
  }
  out.status = Status::NotPositiveDefinite;
  out.message = "the kernel matrix of the centres is not positive definite even with a jitter of 1e-2 times its "
                "mean diagonal (check the inputs and kernel parameters)";
  out.l.resize(0, 0);
  return out;
}

namespace {

// The jittered factor of the centres' kernel matrix K_mm.
JitteredCholesky factor_gram(const Kernel& kernel, const PointSet& centres, const TileOptions& tiles) {
  Matrix kmm(centres.size(), centres.size());
  gram_symmetric_into(kernel, centres, kmm, false, tiles);
  return factor_with_jitter(kmm);
}

}  // namespace

CentreFactor factor_centre_gram(const Kernel& kernel, const PointSet& train, const std::vector<Index>& centres,
                                const TileOptions& tiles) {
  if (centres.empty()) throw_invalid("centres", ">= 1", "0");
  CentreFactor f;
  f.centres = select_rows(train, centres);
  f.chol = factor_gram(kernel, f.centres, tiles);
  return f;
}

CentreFactor factor_centre_gram(const distributed::Partition& rows, const Kernel& kernel, const PointSet& train,
                                const std::vector<Index>& centres, const TileOptions& tiles) {
  rows.comm->run([&] {
    if (centres.empty()) throw_invalid("centres", ">= 1", "0");
  });
  CentreFactor f;
  f.centres = select_rows(rows, train, centres);
  rows.comm->run([&] { f.chol = factor_gram(kernel, f.centres, tiles); });
  return f;
}

double condition_estimate(const MatrixCRef& l) {
  const Index m = l.rows();
  const auto lower = l.triangularView<Eigen::Lower>();
  double trace = 0.0;  // trace(L·Lᵀ) = ‖L‖_F² over the lower triangle
  for (Index j = 0; j < m; ++j) trace += l.col(j).tail(m - j).squaredNorm();
  // A fixed, non-degenerate start vector (not orthogonal to any eigenvector
  // in practice).
  Vector v(m);
  for (Index i = 0; i < m; ++i) v[i] = 1.0 + 0.5 * std::sin(0.7 * static_cast<double>(i) + 0.3);
  v.normalize();
  double inv_max = 0.0;
  for (int step = 0; step < 30; ++step) {
    lower.solveInPlace(v);              // L⁻¹v
    lower.transpose().solveInPlace(v);  // L⁻ᵀL⁻¹v = A⁻¹v
    const double norm = v.norm();
    if (!std::isfinite(norm) || norm == 0.0) return std::numeric_limits<double>::infinity();
    const double previous = inv_max;
    inv_max = norm;  // ‖A⁻¹v‖ for the unit v of the previous step (non-decreasing)
    v /= norm;
    if (step >= 4 && inv_max <= previous * (1.0 + 1e-3)) break;
  }
  return trace * inv_max;
}

bool streaming_options_valid(Index block_rows, const TileOptions& tiles, const CentreOptions& centres,
                             std::string* why) {
  if (block_rows < 0) {
    if (why != nullptr) *why = "block_rows: expected >= 0 (0 = automatic), got " + std::to_string(block_rows);
    return false;
  }
  if (tiles.tile_size < 1) {
    if (why != nullptr) *why = "tile_size: expected >= 1, got " + std::to_string(tiles.tile_size);
    return false;
  }
  return centres.is_valid(why);
}

bool centre_solver_options_valid(Index rank, Index block_rows, const TileOptions& tiles, const CentreOptions& centres,
                                 std::string* why) {
  if (rank < 1) {
    if (why != nullptr) *why = "rank: expected >= 1, got " + std::to_string(rank);
    return false;
  }
  return streaming_options_valid(block_rows, tiles, centres, why);
}

Index default_block_rows(Index m) {
  // 16 MiB of doubles per block: below glibc's largest mmap threshold (32 MiB),
  // so the blocks' scratch memory is reused rather than mapped afresh.
  const Index target = Index{1} << 21;
  return std::clamp<Index>(target / std::max<Index>(m, 1), 256, 16384);
}

void for_each_whitened_block(const Kernel& kernel, const PointSet& x, const PointSet& centres,
                             const MatrixCRef& l, Index block_rows,
                             const std::function<void(Index, MatrixRef)>& consume, const TileOptions& tiles) {
  Matrix work;
  for_each_row_block(
      kernel, x, centres, block_rows,
      [&](Index first, const MatrixCRef& block) {
        work = block;
        solve_right_lower_transposed(l, work);
        consume(first, work);
      },
      tiles);
}

std::vector<Index> choose_centres(const distributed::Partition& rows, const Kernel& kernel, const PointSet& train,
                                  Index rank, const CentreOptions& options, const std::vector<double>& lambda,
                                  const TileOptions& tiles) {
  const Index n = rows.total;
  rows.comm->run([&] {
    if (rank < 1) throw_invalid("rank", ">= 1", std::to_string(rank));
    if (rank > n) {
      throw_invalid("rank", "<= n = " + std::to_string(n) + " (the number of training samples)", std::to_string(rank));
    }
  });
  CentreOptions c = options;
  c.tiles = tiles;
  if (c.method == CentreSelection::Leverage && c.leverage_lambda == 0.0) {
    const double smallest = lambda.empty() ? 0.0 : *std::min_element(lambda.begin(), lambda.end());
    const double mean_diag = diagonal_sum(rows, kernel, train) / static_cast<double>(n);
    c.leverage_lambda = smallest > 0.0 ? smallest : 1e-6 * mean_diag;
  }
  return select_centres(rows, kernel, train, rank, c);
}

std::vector<Index> choose_centres(const Kernel& kernel, const PointSet& train, Index rank, const CentreOptions& options,
                                  const std::vector<double>& lambda, const TileOptions& tiles) {
  return choose_centres(distributed::Partition::local(train.size()), kernel, train, rank, options, lambda, tiles);
}

double diagonal_sum(const distributed::Partition& rows, const Kernel& kernel, const PointSet& points) {
  double sum = 0.0;
  for (Index i = 0; i < points.size(); ++i) sum += kernel.diagonal(points, i);
  rows.comm->sum(&sum, 1);
  return sum;
}

PointSet select_rows(const distributed::Partition& rows, const PointSet& points, const std::vector<Index>& global) {
  if (rows.comm->size() == 1) {
    PointSet out;
    rows.comm->run([&] { out = select_rows(points, global); });
    return out;
  }
  PointSet out;
  out.features = distributed::gather_rows(rows, points.features, global);
  return out;
}

PointSet select_rows(const PointSet& points, const std::vector<Index>& rows) {
  PointSet out;
  out.features.resize(static_cast<Index>(rows.size()), points.features.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Index r = rows[i];
    if (r < 0 || r >= points.size()) {
      throw_invalid("point index", "in [0, " + std::to_string(points.size()) + ")", std::to_string(r));
    }
    out.features.row(static_cast<Index>(i)) = points.features.row(r);
  }
  return out;
}

// ---- feature-space ridge ----

FeatureRidge::FeatureRidge(Index dim, Index outputs, int folds) : dim_(dim), outputs_(outputs), folds_(folds) {
  if (dim < 1) throw_invalid("feature dimension", ">= 1", std::to_string(dim));
  if (outputs < 1) throw_invalid("outputs", ">= 1", std::to_string(outputs));
  if (folds < 0) throw_invalid("folds", ">= 0", std::to_string(folds));
  const std::size_t parts = folds == 0 ? 1 : static_cast<std::size_t>(folds);
  require_memory("the feature-space normal equations (D = " + std::to_string(dim) + " features" +
                     (folds > 0 ? ", " + std::to_string(folds) + " folds" : std::string()) + ")",
                 8.0 * static_cast<double>(parts) * static_cast<double>(dim) * static_cast<double>(dim + outputs));
  g_.assign(parts, Matrix::Zero(dim, dim));
  c_.assign(parts, Matrix::Zero(dim, outputs));
  yy_.assign(parts, Vector::Zero(outputs));
  count_.assign(parts, 0);
}

void FeatureRidge::accumulate(int f, const double* z, Index ldz, Index rows, const double* y, Index ldy) {
  if (rows == 0) return;
  const auto p = static_cast<std::size_t>(f);
  const ConstBlock Z(z, rows, dim_, Eigen::OuterStride<>(ldz));
  add_gram_tn(g_[p], Z);
  const ConstBlock Y(y, rows, outputs_, Eigen::OuterStride<>(ldy));
  add_product_tn(c_[p], Z, Y);
  yy_[p] += Y.colwise().squaredNorm().transpose();
  count_[p] += rows;
}

void FeatureRidge::add(const MatrixCRef& z, const MatrixCRef& y) {
  if (folds_ != 0) throw_invalid("FeatureRidge::add", "fold ids (the accumulator has folds)", "none");
  if (z.cols() != dim_ || y.cols() != outputs_ || y.rows() != z.rows()) {
    throw_invalid("ridge block", std::to_string(dim_) + " feature and " + std::to_string(outputs_) + " target columns",
                  std::to_string(z.cols()) + " and " + std::to_string(y.cols()));
  }
  accumulate(0, z.data(), z.outerStride(), z.rows(), y.data(), y.outerStride());
}

void FeatureRidge::add(const MatrixCRef& z, const MatrixCRef& y, const int* fold) {
  if (folds_ == 0) {
    add(z, y);
    return;
  }
  if (z.cols() != dim_ || y.cols() != outputs_ || y.rows() != z.rows()) {
    throw_invalid("ridge block", std::to_string(dim_) + " feature and " + std::to_string(outputs_) + " target columns",
                  std::to_string(z.cols()) + " and " + std::to_string(y.cols()));
  }
  const Index r = z.rows();
  std::vector<Index> members;
  for (int f = 0; f < folds_; ++f) {
    members.clear();
    for (Index i = 0; i < r; ++i) {
      if (fold[i] == f) members.push_back(i);
    }
    if (members.empty()) continue;
    const auto rows = static_cast<Index>(members.size());
    if (rows == r) {  // the whole block is one fold: no copy
      accumulate(f, z.data(), z.outerStride(), r, y.data(), y.outerStride());
      continue;
    }
    gather_z_.resize(rows, dim_);
    gather_y_.resize(rows, outputs_);
    for (Index k = 0; k < rows; ++k) {
      gather_y_.row(k) = y.row(members[static_cast<std::size_t>(k)]);
    }
    for (Index c = 0; c < dim_; ++c) {
      const double* src = z.data() + c * z.outerStride();
      double* dst = gather_z_.data() + c * rows;
      for (Index k = 0; k < rows; ++k) dst[k] = src[members[static_cast<std::size_t>(k)]];
    }
    accumulate(f, gather_z_.data(), rows, rows, gather_y_.data(), rows);
  }
}

void FeatureRidge::whiten(const MatrixCRef& l) {
  for (std::size_t f = 0; f < g_.size(); ++f) {
    Matrix full = g_[f].selfadjointView<Eigen::Lower>();
    solve_right_lower_transposed(l, full);                   // G·L⁻ᵀ
    l.triangularView<Eigen::Lower>().solveInPlace(full);     // L⁻¹·G·L⁻ᵀ
    g_[f] = full;
    l.triangularView<Eigen::Lower>().solveInPlace(c_[f]);
  }
}

FeatureRidge::Solution solve_ridge(const Matrix& g, const Matrix& c, const std::vector<double>& lambda,
                                   bool keep_factors) {
  FeatureRidge::Solution sol;
  const Index d = g.rows();
  sol.w.resize(d, c.cols());
  std::vector<bool> done(lambda.size(), false);
  Matrix a(d, d);
  for (std::size_t j = 0; j < lambda.size(); ++j) {
    if (done[j]) continue;
    std::vector<Index> cols;
    for (std::size_t k = j; k < lambda.size(); ++k) {
      if (!done[k] && lambda[k] == lambda[j]) cols.push_back(static_cast<Index>(k));
    }
    a.triangularView<Eigen::Lower>() = g.triangularView<Eigen::Lower>();
    a.diagonal().array() += lambda[j];
    const CholeskyInfo info = cholesky_in_place(a, CholeskyBackend::Tiled);
    if (info.status != Status::Successful) {
      sol.status = info.status;
      sol.message = "the regularised feature-space system is not positive definite (lambda = " +
                    format_value(lambda[j]) + "): increase lambda";
      sol.w.resize(0, 0);
      return sol;
    }
    if (keep_factors) {
      sol.factors.lambdas.push_back(lambda[j]);
      sol.factors.factors.emplace_back(a.triangularView<Eigen::Lower>());
    }
    Matrix rhs(d, static_cast<Index>(cols.size()));
    for (std::size_t k = 0; k < cols.size(); ++k) rhs.col(static_cast<Index>(k)) = c.col(cols[k]);
    cholesky_solve_in_place(a, rhs);
    if (!rhs.allFinite()) {
      sol.status = Status::NumericalIssue;
      sol.message = "non-finite coefficients (lambda = " + format_value(lambda[j]) + "): increase lambda";
      sol.w.resize(0, 0);
      return sol;
    }
    for (std::size_t k = 0; k < cols.size(); ++k) {
      sol.w.col(cols[k]) = rhs.col(static_cast<Index>(k));
      done[static_cast<std::size_t>(cols[k])] = true;
    }
  }
  sol.status = Status::Successful;
  return sol;
}

FeatureRidge::Solution FeatureRidge::solve(const std::vector<double>& lambda, bool keep_factors) const {
  return solve(lambda, distributed::self(), 0, keep_factors);
}

FeatureRidge::Solution FeatureRidge::solve(const std::vector<double>& lambda, const distributed::Communicator& comm,
                                           Index scalapack_min_dim, bool keep_factors) const {
  const bool grid = !keep_factors && comm.size() > 1 && dim_ >= scalapack_min_dim &&
                    distributed::detail::scalapack_available(comm);
  Solution sol;
  comm.run([&] {
    if (static_cast<Index>(lambda.size()) != outputs_) {
      throw_invalid("lambda", std::to_string(outputs_) + " values (one per output)", std::to_string(lambda.size()));
    }
    if (!grid && g_.size() == 1) sol = solve_ridge(g_[0], c_[0], lambda, keep_factors);
  });
  if (!grid && g_.size() == 1) return sol;
  Matrix g = g_[0];
  Matrix c = c_[0];
  for (std::size_t f = 1; f < g_.size(); ++f) {
    g.triangularView<Eigen::Lower>() += g_[f];
    c += c_[f];
  }
  if (grid) return distributed::detail::solve_ridge_scalapack(comm, g, c, lambda);
  comm.run([&] { sol = solve_ridge(g, c, lambda, keep_factors); });
  return sol;
}

Vector FeatureRidge::target_quadratic(const Solution& sol, const std::vector<double>& lambda) const {
  Vector yy = Vector::Zero(outputs_);
  Matrix c = Matrix::Zero(dim_, outputs_);
  for (std::size_t f = 0; f < c_.size(); ++f) {
    yy += yy_[f];
    c += c_[f];
  }
  Vector q(outputs_);
  for (Index j = 0; j < outputs_; ++j) {
    const double l = lambda[static_cast<std::size_t>(j)];
    q[j] = l > 0.0 ? (yy[j] - c.col(j).dot(sol.w.col(j))) / l : std::numeric_limits<double>::quiet_NaN();
  }
  return q;
}

void FeatureRidge::sum_over(const distributed::Communicator& comm) {
  if (comm.size() == 1) return;
  // One buffer: every part's lower triangle of G, C, yᵀy and count.
  std::vector<double> buffer;
  buffer.reserve(g_.size() * static_cast<std::size_t>(dim_ * (dim_ + 1) / 2 + dim_ * outputs_ + outputs_ + 1));
  for (std::size_t f = 0; f < g_.size(); ++f) {
    for (Index j = 0; j < dim_; ++j) buffer.insert(buffer.end(), &g_[f](j, j), &g_[f](j, j) + (dim_ - j));
    buffer.insert(buffer.end(), c_[f].data(), c_[f].data() + c_[f].size());
    buffer.insert(buffer.end(), yy_[f].data(), yy_[f].data() + yy_[f].size());
    buffer.push_back(static_cast<double>(count_[f]));  // exact below 2^53 samples
  }
  comm.sum(buffer.data(), buffer.size());
  const double* at = buffer.data();
  for (std::size_t f = 0; f < g_.size(); ++f) {
    for (Index j = 0; j < dim_; ++j) {
      std::copy(at, at + (dim_ - j), &g_[f](j, j));
      at += dim_ - j;
    }
    std::copy(at, at + c_[f].size(), c_[f].data());
    at += c_[f].size();
    std::copy(at, at + yy_[f].size(), yy_[f].data());
    at += yy_[f].size();
    count_[f] = static_cast<Index>(*at++);
  }
}

std::vector<Matrix> FeatureRidge::cv_errors(const std::vector<double>& lambdas, int* failures,
                                            const distributed::Communicator& comm) const {
  if (folds_ < 2) throw_invalid("cross-validation folds", ">= 2", std::to_string(folds_));
  // System (f, l) is solved by rank (f·L + l) mod P.
  auto mine = [&](int f, std::size_t l) {
    return (static_cast<std::size_t>(f) * lambdas.size() + l) % static_cast<std::size_t>(comm.size()) ==
           static_cast<std::size_t>(comm.rank());
  };
  int failed = 0;
  std::vector<Matrix> mse(static_cast<std::size_t>(folds_),
                          Matrix::Constant(static_cast<Index>(lambdas.size()), outputs_, 0.0));
  comm.run([&] {
    Matrix g(dim_, dim_);
    Matrix c(dim_, outputs_);
    for (int f = 0; f < folds_; ++f) {
      const auto pf = static_cast<std::size_t>(f);
      bool any = false;
      for (std::size_t l = 0; l < lambdas.size(); ++l) any = any || mine(f, l);
      if (!any) continue;
      // The training system of fold f: the sum of the other folds' parts
      // (the same as "total − fold f", without the cancellation).
      g.setZero();
      c.setZero();
      for (int h = 0; h < folds_; ++h) {
        if (h == f) continue;
        g.triangularView<Eigen::Lower>() += g_[static_cast<std::size_t>(h)];
        c += c_[static_cast<std::size_t>(h)];
      }
      const double nf = static_cast<double>(count_[pf]);
      for (std::size_t l = 0; l < lambdas.size(); ++l) {
        if (!mine(f, l)) continue;
        const std::vector<double> lam(static_cast<std::size_t>(outputs_), lambdas[l]);
        const Solution s = solve_ridge(g, c, lam);
        if (s.status != Status::Successful) {
          ++failed;
          mse[pf].row(static_cast<Index>(l)).setConstant(std::numeric_limits<double>::infinity());
          continue;
        }
        // Σ_{i∈f} (y_i − z_iᵀw)² = yᵀy − 2wᵀZᵀy + wᵀZᵀZw over fold f.
        const Matrix gw = g_[pf].selfadjointView<Eigen::Lower>() * s.w;
        for (Index j = 0; j < outputs_; ++j) {
          const double sse = yy_[pf][j] - 2.0 * s.w.col(j).dot(c_[pf].col(j)) + s.w.col(j).dot(gw.col(j));
          mse[pf](static_cast<Index>(l), j) = std::max(sse, 0.0) / nf;
        }
      }
    }
  });
  if (comm.size() > 1) {  // every system's result from the rank that solved it (the others hold 0)
    std::vector<double> all;
    for (const Matrix& m : mse) all.insert(all.end(), m.data(), m.data() + m.size());
    comm.sum(all.data(), all.size());
    const double* at = all.data();
    for (Matrix& m : mse) {
      std::copy(at, at + m.size(), m.data());
      at += m.size();
    }
    std::int64_t count = failed;
    comm.sum(&count, 1);
    failed = static_cast<int>(count);
  }
  if (failures != nullptr) *failures = failed;
  return mse;
}

int check_folds(const distributed::Partition& rows, const std::vector<int>& folds) {
  const distributed::Communicator& comm = *rows.comm;
  if (comm.size() == 1) {
    int count = 0;
    comm.run([&] { count = check_folds(folds, rows.count); });
    return count;
  }
  double most = 0.0;  // F: the largest fold id + 1 over all ranks
  comm.run([&] {
    if (static_cast<Index>(folds.size()) != rows.count) {
      throw_invalid("folds", std::to_string(rows.count) + " fold ids (one per sample)", std::to_string(folds.size()));
    }
    for (int f : folds) {
      if (f < 0) throw_invalid("fold id", ">= 0", std::to_string(f));
      most = std::max(most, static_cast<double>(f) + 1.0);
    }
  });
  comm.max(&most, 1);
  const auto count = static_cast<int>(most);
  std::vector<std::int64_t> sizes(static_cast<std::size_t>(count), 0);
  for (int f : folds) ++sizes[static_cast<std::size_t>(f)];
  comm.sum(sizes.data(), sizes.size());
  comm.run([&] {
    if (count < 2) throw_invalid("folds", ">= 2 distinct fold ids", std::to_string(count));
    for (int f = 0; f < count; ++f) {
      if (sizes[static_cast<std::size_t>(f)] == 0) {
        throw_invalid("folds", "ids 0 .. F-1 each used at least once", "fold " + std::to_string(f) + " empty");
      }
    }
  });
  return count;
}

int check_folds(const std::vector<int>& folds, Index n) {
  if (static_cast<Index>(folds.size()) != n) {
    throw_invalid("folds", std::to_string(n) + " fold ids (one per sample)", std::to_string(folds.size()));
  }
  int count = 0;
  for (int f : folds) {
    if (f < 0) throw_invalid("fold id", ">= 0", std::to_string(f));
    count = std::max(count, f + 1);
  }
  if (count < 2) throw_invalid("folds", ">= 2 distinct fold ids", std::to_string(count));
  std::vector<Index> sizes(static_cast<std::size_t>(count), 0);
  for (int f : folds) ++sizes[static_cast<std::size_t>(f)];
  for (int f = 0; f < count; ++f) {
    if (sizes[static_cast<std::size_t>(f)] == 0) {
      throw_invalid("folds", "ids 0 .. F-1 each used at least once", "fold " + std::to_string(f) + " empty");
    }
  }
  return count;
}

}  // namespace dynkern::detail
