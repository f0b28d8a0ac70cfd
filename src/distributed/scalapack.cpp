// ScaLAPACK solves (builds with DYNKERN_MPI): a BLACS grid over the MPI
// communicator, matrices in the 2-D block-cyclic layout, pdpotrf/pdpotrs.
// libscalapack-openmpi exports the Fortran symbols (and BLACS's C ones);
// there is no header, so they are declared here, with gfortran's hidden
// string-length arguments.
#include "distributed/scalapack.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "distributed/mpi_communicator.hpp"
#include "dynkern/core/error.hpp"
#include "tiles/engine.hpp"

extern "C" {
int Csys2blacs_handle(MPI_Comm comm);
void Cfree_blacs_system_handle(int handle);
void Cblacs_gridinit(int* context, const char* order, int nprow, int npcol);
void Cblacs_gridinfo(int context, int* nprow, int* npcol, int* myrow, int* mycol);
void Cblacs_gridexit(int context);
int numroc_(const int* n, const int* nb, const int* iproc, const int* isrcproc, const int* nprocs);
void descinit_(int* desc, const int* m, const int* n, const int* mb, const int* nb, const int* irsrc, const int* icsrc,
               const int* ictxt, const int* lld, int* info);
void pdpotrf_(const char* uplo, const int* n, double* a, const int* ia, const int* ja, const int* desca, int* info,
              std::size_t uplo_len);
void pdpotrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* ia, const int* ja,
              const int* desca, double* b, const int* ib, const int* jb, const int* descb, int* info,
              std::size_t uplo_len);
}

namespace dynkern::distributed::detail {

namespace {

// Block size of the block-cyclic layout (rows and columns of a block).
constexpr int kBlock = 128;

// Seconds since the last lap (or construction).
class Clock {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

int to_int(Index v, const char* what) {
  if (v > std::numeric_limits<int>::max()) {
    throw_invalid(what, "at most 2^31 - 1 (ScaLAPACK's int indices)", std::to_string(v));
  }
  return static_cast<int>(v);
}

// A BLACS process grid over an MPI communicator: P = rows × cols with rows
// the largest divisor of P not above √P (as square as P allows).
class Grid {
 public:
  explicit Grid(const MpiCommunicator& comm) {
    const int p = comm.size();
    for (int r = 1; r * r <= p; ++r) {
      if (p % r == 0) rows_ = r;
    }
    cols_ = p / rows_;
    handle_ = Csys2blacs_handle(comm.handle());
    context_ = handle_;
    Cblacs_gridinit(&context_, "Row", rows_, cols_);
    Cblacs_gridinfo(context_, &rows_, &cols_, &my_row_, &my_col_);
  }
  ~Grid() {
    Cblacs_gridexit(context_);
    Cfree_blacs_system_handle(handle_);
  }
  Grid(const Grid&) = delete;
  Grid& operator=(const Grid&) = delete;

  int context() const { return context_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int my_row() const { return my_row_; }
  int my_col() const { return my_col_; }

 private:
  int handle_ = 0;
  int context_ = 0;
  int rows_ = 1;
  int cols_ = 1;
  int my_row_ = 0;
  int my_col_ = 0;
};

// This rank's part of an n × c matrix in the grid's block-cyclic layout
// (kBlock × kBlock blocks, block (0, 0) on process (0, 0)), column-major.
class BlockCyclic {
 public:
  BlockCyclic(const Grid& grid, Index n, Index c) : grid_(grid) {
    const int nb = kBlock;
    const int zero = 0;
    const int rows = to_int(n, "matrix rows");
    const int cols = to_int(c, "matrix columns");
    const int my_row = grid.my_row();
    const int my_col = grid.my_col();
    const int grid_rows = grid.rows();
    const int grid_cols = grid.cols();
    local_rows_ = numroc_(&rows, &nb, &my_row, &zero, &grid_rows);
    local_cols_ = numroc_(&cols, &nb, &my_col, &zero, &grid_cols);
    const int lld = std::max(1, local_rows_);
    const int context = grid.context();
    int info = 0;
    descinit_(desc_, &rows, &cols, &nb, &nb, &zero, &zero, &context, &lld, &info);
    if (info != 0) throw_invalid("ScaLAPACK descriptor", "info 0", std::to_string(info));
    local_.resize(lld, std::max(1, local_cols_));
    local_.setZero();
  }

  Index local_rows() const { return local_rows_; }
  Index local_cols() const { return local_cols_; }
  Matrix& local() { return local_; }
  const int* desc() const { return desc_; }
  // Global row of local row i, global column of local column j.
  Index global_row(Index i) const { return ((i / kBlock) * grid_.rows() + grid_.my_row()) * kBlock + i % kBlock; }
  Index global_col(Index j) const { return ((j / kBlock) * grid_.cols() + grid_.my_col()) * kBlock + j % kBlock; }
  // Local row of global row g, or −1 when another process row holds it.
  Index local_row(Index g) const {
    const Index block = g / kBlock;
    if (block % grid_.rows() != grid_.my_row()) return -1;
    return (block / grid_.rows()) * kBlock + g % kBlock;
  }

 private:
  const Grid& grid_;
  int local_rows_ = 0;
  int local_cols_ = 0;
  int desc_[9] = {};
  Matrix local_;
};

// Outcome of a factorization and solve.
struct SpdSolve {
  Status status = Status::NotComputed;
  Index failed_column = -1;  // first failing column (global), or −1
  Matrix x;                  // n × c, on every rank
};

// Factors the lower part of `a` (the matrix, diagonal shift included) with
// pdpotrf and solves with the columns of `rhs` (n × c, the same on every
// rank) with pdpotrs; X gathered on every rank. With `check_pivots`, a pivot
// at rounding level (L_jj² ≤ 4·√n·u·A_jj, solvers/pivot_check.hpp) is a
// failure, as in the single-process exact solver. Collective.
SpdSolve factor_and_solve(const MpiCommunicator& comm, const Grid& grid, BlockCyclic& a, const Matrix& rhs,
                          bool check_pivots, ScalapackTimes* times = nullptr) {
  const Index n = rhs.rows();
  const int nn = to_int(n, "matrix size");
  const int one = 1;
  // The diagonal before factorization (local entries), for the pivot check.
  std::vector<std::pair<Index, double>> diagonal;
  comm.run([&] {
    for (Index j = 0; j < a.local_cols(); ++j) {
      const Index i = a.local_row(a.global_col(j));
      if (i < 0) continue;
      diagonal.emplace_back(j, a.local()(i, j));
    }
  });
  int info = 0;
  Clock clock;
  pdpotrf_("L", &nn, a.local().data(), &one, &one, a.desc(), &info, 1);
  if (times != nullptr) times->factor += clock.lap();
  SpdSolve out;
  // The first non-finite and the first negligible pivot over the ranks, as
  // the largest −j (−∞: none).
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  double first[2] = {kNone, kNone};
  comm.run([&] {
    if (info < 0) throw std::runtime_error("pdpotrf: invalid argument " + std::to_string(-info));
    const double tol = 4.0 * std::sqrt(static_cast<double>(n)) * std::numeric_limits<double>::epsilon();
    for (const auto& [j, ajj] : diagonal) {
      const double l = a.local()(a.local_row(a.global_col(j)), j);
      const double minus_g = -static_cast<double>(a.global_col(j));
      if (!std::isfinite(l) || !std::isfinite(ajj)) first[0] = std::max(first[0], minus_g);
      if (check_pivots && !(l * l > tol * std::abs(ajj))) first[1] = std::max(first[1], minus_g);
    }
  });
  comm.max(first, 2);
  if (first[0] > kNone) {
    out.status = Status::NumericalIssue;
    out.failed_column = static_cast<Index>(-first[0]);
    return out;
  }
  if (info > 0 || first[1] > kNone) {
    out.status = Status::NotPositiveDefinite;
    out.failed_column = info > 0 ? info - 1 : static_cast<Index>(-first[1]);
    return out;
  }
  BlockCyclic b(grid, n, rhs.cols());
  comm.run([&] {
    for (Index j = 0; j < b.local_cols(); ++j) {
      for (Index i = 0; i < b.local_rows(); ++i) b.local()(i, j) = rhs(b.global_row(i), b.global_col(j));
    }
  });
  const int nrhs = to_int(rhs.cols(), "right-hand sides");
  pdpotrs_("L", &nn, &nrhs, a.local().data(), &one, &one, a.desc(), b.local().data(), &one, &one, b.desc(), &info, 1);
  comm.run([&] {
    if (info < 0) throw std::runtime_error("pdpotrs: invalid argument " + std::to_string(-info));
    out.x = Matrix::Zero(n, rhs.cols());  // each entry from its one owner (the others add zeros)
    for (Index j = 0; j < b.local_cols(); ++j) {
      for (Index i = 0; i < b.local_rows(); ++i) out.x(b.global_row(i), b.global_col(j)) = b.local()(i, j);
    }
  });
  comm.sum(out.x.data(), static_cast<std::size_t>(out.x.size()));
  if (times != nullptr) times->solve += clock.lap();
  out.status = Status::Successful;
  return out;
}

// The columns of `lambda` grouped by value (one factorization per group).
std::vector<std::vector<Index>> groups_of(const std::vector<double>& lambda) {
  std::vector<std::vector<Index>> groups;
  std::vector<bool> done(lambda.size(), false);
  for (std::size_t j = 0; j < lambda.size(); ++j) {
    if (done[j]) continue;
    groups.emplace_back();
    for (std::size_t c = j; c < lambda.size(); ++c) {
      if (!done[c] && lambda[c] == lambda[j]) {
        groups.back().push_back(static_cast<Index>(c));
        done[c] = true;
      }
    }
  }
  return groups;
}

Matrix columns_of(const MatrixCRef& m, const std::vector<Index>& cols) {
  Matrix out(m.rows(), static_cast<Index>(cols.size()));
  for (std::size_t c = 0; c < cols.size(); ++c) out.col(static_cast<Index>(c)) = m.col(cols[c]);
  return out;
}

// K's lower part (and the diagonal blocks whole) in a's local blocks: for
// each local column block, the rows of the local row blocks at or below it,
// by the tile engine (parallel over tiles); `x`: all training points.
void fill_gram(const Kernel& kernel, const PointSet& x, const Grid& grid, BlockCyclic& a, Index tile) {
  PointSet rows;  // this rank's local rows, in local order
  rows.features.resize(a.local_rows(), x.features.cols());
  for (Index i = 0; i < a.local_rows(); ++i) rows.features.row(i) = x.features.row(a.global_row(i));
  const Index ld = a.local().outerStride();
  for (Index j0 = 0; j0 < a.local_cols(); j0 += kBlock) {
    const Index width = std::min<Index>(kBlock, a.local_cols() - j0);
    const Index global_block = a.global_col(j0) / kBlock;
    PointSet cols;
    cols.features = x.features.middleRows(a.global_col(j0), width);
    // First local row block whose global block is at or below this one.
    const Index below = global_block <= grid.my_row() ? 0 : (global_block - grid.my_row() + grid.rows() - 1) / grid.rows();
    const Index i0 = std::min(a.local_rows(), below * kBlock);
    if (i0 >= a.local_rows()) continue;
    double* out = a.local().data() + i0 + j0 * ld;
    kernel.visit([&](const auto& k) { engine::gram_cross(k, rows, i0, a.local_rows(), cols, out, ld, tile); });
  }
}

std::string exact_failure(Status status, double lambda, Index column, Index n) {
  if (status == Status::NumericalIssue) {
    return "the kernel matrix or its Cholesky factor has non-finite entries (lambda = " + format_value(lambda) +
           "): increase lambda or rescale the inputs";
  }
  return "K + lambda*I is not numerically positive definite (lambda = " + format_value(lambda) +
         ", failed at pivot " + std::to_string(column + 1) + " of " + std::to_string(n) + "): increase lambda";
}

}  // namespace

bool scalapack_available(const Communicator& comm) { return as_mpi(comm) != nullptr; }

ExactFit fit_exact_scalapack(const Partition& rows, const Kernel& kernel, const PointSet& train,
                             const MatrixCRef& targets, const std::vector<double>& lambda,
                             const ExactOptions& options, ScalapackTimes* times) {
  const MpiCommunicator* mpi = as_mpi(*rows.comm);
  if (mpi == nullptr) throw_invalid("communicator", "an MPI communicator", "another kind");
  const Communicator& comm = *mpi;
  std::vector<double> lam;
  comm.run([&] {
    options.tiles.validate();
    if (rows.total < 1) throw_invalid("training set", ">= 1 sample", "0");
    if (train.size() != rows.count) throw_invalid("training points", std::to_string(rows.count), std::to_string(train.size()));
    if (targets.rows() != train.size()) {
      throw_invalid("targets rows", std::to_string(train.size()), std::to_string(targets.rows()));
    }
    lam = expand_lambda(lambda, targets.cols());
    if (!targets.allFinite()) throw_invalid("targets", "finite values", "NaN or Inf");
    if (options.keep_variance) {
      throw InvalidArgument("keep_variance: the predictive variance of exact KRR keeps the whole n x n factor on one "
                            "process; fit it without mpirun (or use the nystrom or rff solver)");
    }
  });
  const Index n = rows.total;
  // Every rank holds all points' features and all targets (n·(d + k)
  // doubles): its blocks of K need rows and columns from anywhere.
  std::vector<Index> all(static_cast<std::size_t>(n));
  std::iota(all.begin(), all.end(), Index{0});
  PointSet x;
  x.features = gather_rows(rows, train.features, all);
  const Matrix y = gather_rows(rows, targets, all);
  const Grid grid(*mpi);
  ExactFit fit;
  fit.alpha.resize(n, targets.cols());
  for (const std::vector<Index>& group : groups_of(lam)) {
    const double l = lam[static_cast<std::size_t>(group.front())];
    BlockCyclic a(grid, n, n);
    Clock clock;
    comm.run([&] {
      fill_gram(kernel, x, grid, a, options.tiles.tile_size);
      for (Index j = 0; j < a.local_cols(); ++j) {
        const Index i = a.local_row(a.global_col(j));
        if (i >= 0) a.local()(i, j) += l;
      }
    });
    if (times != nullptr) times->gram += clock.lap();
    const SpdSolve s = factor_and_solve(*mpi, grid, a, columns_of(y, group), true, times);
    if (s.status != Status::Successful) {
      fit.status = s.status;
      fit.message = exact_failure(s.status, l, s.failed_column, n);
      fit.alpha.resize(0, 0);
      return fit;
    }
    if (!s.x.allFinite()) {
      fit.status = Status::NumericalIssue;
      fit.message = "the coefficients are not finite (lambda = " + format_value(l) + "): increase lambda";
      fit.alpha.resize(0, 0);
      return fit;
    }
    for (std::size_t c = 0; c < group.size(); ++c) fit.alpha.col(group[c]) = s.x.col(static_cast<Index>(c));
  }
  fit.target_quadratic = (y.array() * fit.alpha.array()).colwise().sum().transpose();  // yᵀα, as fit_exact
  fit.status = Status::Successful;
  return fit;
}

dynkern::detail::FeatureRidge::Solution solve_ridge_scalapack(const Communicator& comm, const Matrix& g,
                                                              const Matrix& c, const std::vector<double>& lambda) {
  const MpiCommunicator* mpi = as_mpi(comm);
  if (mpi == nullptr) throw_invalid("communicator", "an MPI communicator", "another kind");
  const Index d = g.rows();
  const Grid grid(*mpi);
  dynkern::detail::FeatureRidge::Solution sol;
  sol.w.resize(d, c.cols());
  for (const std::vector<Index>& group : groups_of(lambda)) {
    const double l = lambda[static_cast<std::size_t>(group.front())];
    BlockCyclic a(grid, d, d);
    comm.run([&] {  // this rank's blocks of G's lower triangle, from the replicated G
      for (Index j = 0; j < a.local_cols(); ++j) {
        const Index gj = a.global_col(j);
        for (Index i = 0; i < a.local_rows(); ++i) {
          const Index gi = a.global_row(i);
          if (gi >= gj) a.local()(i, j) = g(gi, gj) + (gi == gj ? l : 0.0);
        }
      }
    });
    const SpdSolve s = factor_and_solve(*mpi, grid, a, columns_of(c, group), false);
    if (s.status != Status::Successful || !s.x.allFinite()) {
      sol.status = s.status != Status::Successful ? s.status : Status::NumericalIssue;
      sol.message = "the regularised feature-space system is not positive definite (lambda = " + format_value(l) +
                    "): increase lambda";
      sol.w.resize(0, 0);
      return sol;
    }
    for (std::size_t k = 0; k < group.size(); ++k) sol.w.col(group[k]) = s.x.col(static_cast<Index>(k));
  }
  sol.status = Status::Successful;
  return sol;
}

}  // namespace dynkern::distributed::detail
