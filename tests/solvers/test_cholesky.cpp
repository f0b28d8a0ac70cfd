// Tests of the dense Cholesky factorization, the triangular solves and the
// lower-from-upper restore (include/dynkern/solvers/cholesky.hpp).
//
// References: Eigen's LLT and LDLT / ColPivHouseholderQR (another
// implementation), A − L·Lᵀ (the defining property), constructed matrices
// whose failing pivot is known in closed form, and naive loops.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "dynkern/core/threads.hpp"
#include "dynkern/solvers/cholesky.hpp"
#include "solvers/cholesky_tiled.hpp"

namespace dynkern {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// SplitMix64 with a 53-bit mantissa conversion: fixed, portable test data.
class TestRng {
 public:
  explicit TestRng(std::uint64_t seed) : state_(seed) {}
  double uniform() {  // in [-1, 1)
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
  }
  Matrix matrix(Index rows, Index cols) {
    Matrix m(rows, cols);
    for (Index j = 0; j < cols; ++j)
      for (Index i = 0; i < rows; ++i) m(i, j) = uniform();
    return m;
  }

 private:
  std::uint64_t state_;
};

// G·Gᵀ/n + shift·I, G uniform in [-1, 1): eigenvalues in about [shift, n/3 + shift].
Matrix random_spd(Index n, std::uint64_t seed, double shift = 0.5) {
  TestRng rng(seed);
  const Matrix g = rng.matrix(n, n);
  Matrix a = g * g.transpose() / static_cast<double>(n);
  a.diagonal().array() += shift;
  // Exactly symmetric (the product's two triangles may differ by rounding).
  a.triangularView<Eigen::StrictlyUpper>() = a.transpose();
  return a;
}

// L0 lower triangular, diagonal in [1, 2), off-diagonal entries in
// [-1/n, 1/n): diagonally dominant, so L0·L0ᵀ is well conditioned.
Matrix dominant_lower(Index n, std::uint64_t seed) {
  TestRng rng(seed);
  Matrix l0 = rng.matrix(n, n).triangularView<Eigen::Lower>();
  l0 /= static_cast<double>(n);
  for (Index j = 0; j < n; ++j) l0(j, j) = 1.5 + 0.5 * static_cast<double>(n) * l0(j, j);
  return l0;
}

Matrix symmetric_product(const Matrix& l0) {
  Matrix a = l0 * l0.transpose();
  a.triangularView<Eigen::StrictlyUpper>() = a.transpose();
  return a;
}

// A copy of `a` whose strict upper triangle is NaN: proves it is not read.
Matrix with_nan_upper(const Matrix& a) {
  Matrix w = a;
  for (Index j = 1; j < w.cols(); ++j) w.col(j).head(j).setConstant(kNaN);
  return w;
}

bool strict_upper_is_nan(const Matrix& w) {
  for (Index j = 1; j < w.cols(); ++j)
    for (Index i = 0; i < j; ++i)
      if (!std::isnan(w(i, j))) return false;
  return true;
}

bool bitwise_equal(const Matrix& x, const Matrix& y) {
  return x.rows() == y.rows() && x.cols() == y.cols() &&
         std::memcmp(x.data(), y.data(), sizeof(double) * static_cast<std::size_t>(x.size())) == 0;
}

Matrix lower_of(const Matrix& w) { return w.triangularView<Eigen::Lower>(); }

double relative_residual(const Matrix& a, const Matrix& l) {
  return (a - l * l.transpose()).norm() / a.norm();
}

const CholeskyBackend kBackends[] = {CholeskyBackend::Tiled, CholeskyBackend::Lapack, CholeskyBackend::Eigen};

std::string backend_name(const testing::TestParamInfo<CholeskyBackend>& info) { return to_string(info.param); }

// ---- factorization, every backend -------------------------------------------

class CholeskyBackendTest : public testing::TestWithParam<CholeskyBackend> {};

TEST_P(CholeskyBackendTest, ReproducesMatrixAndAgreesWithEigenLlt) {
  for (Index n : {1, 2, 127, 128, 129, 500, 1031}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    const Matrix a = random_spd(n, 1000 + static_cast<std::uint64_t>(n));
    Matrix w = with_nan_upper(a);
    const CholeskyInfo info = cholesky_in_place(w, GetParam());
    ASSERT_EQ(info.status, Status::Successful) << info.message();
    EXPECT_TRUE(info.ok());
    EXPECT_EQ(info.failed_column, -1);
    EXPECT_TRUE(strict_upper_is_nan(w)) << "the strict upper triangle was written";
    const Matrix l = lower_of(w);
    EXPECT_LT(relative_residual(a, l), 1e-14);
    const Matrix reference = Eigen::LLT<Matrix>(a).matrixL();
    EXPECT_LT((l - reference).norm() / reference.norm(), 1e-13);
    EXPECT_TRUE((l.diagonal().array() > 0.0).all());
  }
}

TEST_P(CholeskyBackendTest, FactorsABlockOfALargerMatrix) {
  const Index n = 700;
  const Matrix a = random_spd(n, 7);
  TestRng rng(8);
  Matrix big = rng.matrix(n + 9, n + 13);
  const Matrix before = big;
  big.block(4, 6, n, n).triangularView<Eigen::Lower>() = a;
  auto view = big.block(4, 6, n, n);
  const CholeskyInfo info = cholesky_in_place(view, GetParam());
  ASSERT_TRUE(info.ok()) << info.message();
  Matrix outside = big;
  outside.block(4, 6, n, n).triangularView<Eigen::Lower>() = before.block(4, 6, n, n);
  EXPECT_TRUE(bitwise_equal(outside, before)) << "entries outside the lower triangle of the block changed";
  const Matrix l = big.block(4, 6, n, n).triangularView<Eigen::Lower>();
  EXPECT_LT(relative_residual(a, l), 1e-14);
}

TEST_P(CholeskyBackendTest, ReportsTheFirstNonPositivePivot) {
  // A = L0·L0ᵀ has pivots d_j = L0(j, j)²; lowering A(k, k) by
  // L0(k, k)² + 1 makes d_k = −1 while d_j ≥ 1 for j < k. L0 is diagonally
  // dominant (off-diagonal entries ≤ 1/n), so A is well conditioned and the
  // computed pivots are these up to rounding.
  const Index n = 1031;
  const Matrix l0 = dominant_lower(n, 11);
  const Matrix a0 = symmetric_product(l0);
  for (Index k : {0, 1, 200, 255, 256, 257, 383, 384, 1000, 1030}) {
    SCOPED_TRACE("k = " + std::to_string(k));
    Matrix a = a0;
    a(k, k) -= l0(k, k) * l0(k, k) + 1.0;
    Matrix w = with_nan_upper(a);
    const CholeskyInfo info = cholesky_in_place(w, GetParam());
    EXPECT_EQ(info.status, Status::NotPositiveDefinite);
    EXPECT_FALSE(info.ok());
    EXPECT_EQ(info.failed_column, k);
    EXPECT_NEAR(info.pivot, -1.0, 1e-8);
    EXPECT_TRUE(strict_upper_is_nan(w));
    const std::string message = info.message();
    EXPECT_NE(message.find("not positive definite"), std::string::npos) << message;
    EXPECT_NE(message.find("column " + std::to_string(k)), std::string::npos) << message;
    EXPECT_NE(message.find("lambda"), std::string::npos) << message;
  }
}

TEST_P(CholeskyBackendTest, ZeroAndNegativeMatricesFailAtColumnZero) {
  Matrix zero = Matrix::Zero(300, 300);
  CholeskyInfo info = cholesky_in_place(zero, GetParam());
  EXPECT_EQ(info.status, Status::NotPositiveDefinite);
  EXPECT_EQ(info.failed_column, 0);
  EXPECT_EQ(info.pivot, 0.0);
  Matrix negative = -random_spd(300, 3);
  info = cholesky_in_place(negative, GetParam());
  EXPECT_EQ(info.status, Status::NotPositiveDefinite);
  EXPECT_EQ(info.failed_column, 0);
  EXPECT_LT(info.pivot, 0.0);
}

TEST_P(CholeskyBackendTest, NonFiniteInputIsANumericalIssueAtItsRow) {
  const Index n = 600;
  const Matrix a = random_spd(n, 21);
  struct Case {
    Index i, j;
    double value;
  };
  for (const Case c : {Case{0, 0, kNaN}, Case{5, 5, kNaN}, Case{300, 12, kNaN}, Case{599, 598, kNaN},
                       Case{260, 259, kNaN}, Case{450, 450, kInf}, Case{400, 3, -kInf}, Case{257, 100, kInf}}) {
    SCOPED_TRACE("entry (" + std::to_string(c.i) + ", " + std::to_string(c.j) + ") = " + format_value(c.value));
    Matrix w = a;
    w(c.i, c.j) = c.value;
    const CholeskyInfo info = cholesky_in_place(w, GetParam());
    EXPECT_EQ(info.status, Status::NumericalIssue);
    // The first pivot that depends on a_ij (i ≥ j) is pivot i.
    EXPECT_EQ(info.failed_column, c.i);
    EXPECT_FALSE(std::isfinite(info.pivot));
    EXPECT_NE(info.message().find("NaN or Inf"), std::string::npos);
  }
}

TEST_P(CholeskyBackendTest, IgnoresTheStrictUpperTriangle) {
  const Matrix a = random_spd(777, 31);
  Matrix clean = a;
  ASSERT_TRUE(cholesky_in_place(clean, GetParam()).ok());
  if (GetParam() == CholeskyBackend::Lapack) return;  // dpotrf's bits may depend on the schedule
  Matrix dirty = with_nan_upper(a);
  ASSERT_TRUE(cholesky_in_place(dirty, GetParam()).ok());
  EXPECT_TRUE(bitwise_equal(lower_of(clean), lower_of(dirty)));
}

TEST_P(CholeskyBackendTest, EmptyMatrixIsSuccessful) {
  Matrix empty(0, 0);
  EXPECT_TRUE(cholesky_in_place(empty, GetParam()).ok());
}

INSTANTIATE_TEST_SUITE_P(Backends, CholeskyBackendTest, testing::ValuesIn(kBackends), backend_name);

// ---- the tiled factorization with small tiles -------------------------------

TEST(CholeskyTiled, ManyPartialTilesAgreeWithEigenLlt) {
  for (Index n : {1, 2, 7, 31, 64, 100, 129}) {
    const Matrix a = random_spd(n, 50 + static_cast<std::uint64_t>(n));
    const Matrix reference = Eigen::LLT<Matrix>(a).matrixL();
    for (Index tile : {1, 3, 8, 16, 32, 50}) {
      if (tile == 1 && n > 31) continue;  // n³/6 tasks
      SCOPED_TRACE("n = " + std::to_string(n) + ", tile = " + std::to_string(tile));
      Matrix w = with_nan_upper(a);
      ASSERT_EQ(cholesky_detail::factor_tiled(w.data(), n, n, tile), -1);
      EXPECT_TRUE(strict_upper_is_nan(w));
      const Matrix l = lower_of(w);
      EXPECT_LT(relative_residual(a, l), 1e-14);
      EXPECT_LT((l - reference).norm() / reference.norm(), 1e-13);
    }
  }
}

TEST(CholeskyTiled, FailingColumnWithSmallTiles) {
  const Index n = 97;
  const Matrix l0 = dominant_lower(n, 61);
  const Matrix a0 = symmetric_product(l0);
  for (Index k : {0, 15, 16, 17, 60, 96}) {
    Matrix a = a0;
    a(k, k) -= l0(k, k) * l0(k, k) + 1.0;
    EXPECT_EQ(cholesky_detail::factor_tiled(a.data(), n, n, 16), k);
  }
}

TEST(CholeskyTiled, TileSizeDependsOnlyOnN) {
  for (Index n : {1, 500, 1500, 1501, 5000}) {
    const Index tile = cholesky_detail::default_factor_tile(n);
    EXPECT_GE(tile, 128);
    EXPECT_EQ(tile % 64, 0);
  }
}

// ---- determinism across thread counts ---------------------------------------

class ThreadsGuard {
 public:
  ThreadsGuard() = default;
  ThreadsGuard(const ThreadsGuard&) = delete;
  ThreadsGuard& operator=(const ThreadsGuard&) = delete;
  ~ThreadsGuard() { set_num_threads(0); }
};

TEST(CholeskyDeterminism, TiledAndEigenAreBitwiseIdenticalAt1And2Threads) {
  ThreadsGuard guard;
  const Index n = 1500;  // six 256-row tiles: the task graph runs in parallel
  const Matrix a = random_spd(n, 71);
  for (CholeskyBackend backend : {CholeskyBackend::Tiled, CholeskyBackend::Eigen}) {
    SCOPED_TRACE(to_string(backend));
    std::vector<Matrix> results;
    for (int threads : {1, 2, 3}) {
      set_num_threads(threads);
      ASSERT_EQ(num_threads(), threads);
      Matrix w = a;
      ASSERT_TRUE(cholesky_in_place(w, backend).ok());
      results.push_back(w);
    }
    EXPECT_TRUE(bitwise_equal(results[0], results[1]));
    EXPECT_TRUE(bitwise_equal(results[0], results[2]));
  }
}

TEST(CholeskyDeterminism, SolvesAreBitwiseIdenticalAt1And2Threads) {
  ThreadsGuard guard;
  const Index n = 1500;
  Matrix l = random_spd(n, 72);
  ASSERT_TRUE(cholesky_in_place(l).ok());
  TestRng rng(73);
  for (Index k : {1, 7, 300}) {
    SCOPED_TRACE("k = " + std::to_string(k));
    const Matrix b = rng.matrix(n, k);
    std::vector<Matrix> results;
    for (int threads : {1, 2, 3}) {
      set_num_threads(threads);
      Matrix x = b;
      cholesky_solve_in_place(l, x);
      results.push_back(x);
    }
    EXPECT_TRUE(bitwise_equal(results[0], results[1]));
    EXPECT_TRUE(bitwise_equal(results[0], results[2]));
  }
}

// ---- solves ------------------------------------------------------------------

TEST(CholeskySolve, AgreesWithDenseSolvers) {
  for (Index n : {1, 2, 129, 500, 1031}) {
    const Matrix a = random_spd(n, 80 + static_cast<std::uint64_t>(n));
    Matrix l = with_nan_upper(a);
    ASSERT_TRUE(cholesky_in_place(l).ok());
    const Eigen::ColPivHouseholderQR<Matrix> qr(a);
    TestRng rng(90 + static_cast<std::uint64_t>(n));
    for (Index k : {1, 3, 7, 130, 300}) {
      SCOPED_TRACE("n = " + std::to_string(n) + ", k = " + std::to_string(k));
      const Matrix b = rng.matrix(n, k);
      Matrix x = b;
      cholesky_solve_in_place(l, x);
      ASSERT_TRUE(x.allFinite()) << "the NaN upper triangle of L was read";
      const Matrix reference = qr.solve(b);
      EXPECT_LT((x - reference).norm() / reference.norm(), 1e-12);
      EXPECT_LT((a * x - b).norm() / b.norm(), 1e-13);
    }
  }
}

TEST(CholeskySolve, TriangularSolvesAgreeWithEigen) {
  const Index n = 1031;
  Matrix l = with_nan_upper(random_spd(n, 95));
  ASSERT_TRUE(cholesky_in_place(l).ok());
  const Matrix lower = lower_of(l);
  TestRng rng(96);
  for (Index k : {1, 7, 200}) {
    SCOPED_TRACE("k = " + std::to_string(k));
    const Matrix b = rng.matrix(n, k);
    Matrix y = b;
    solve_lower_in_place(l, y);
    const Matrix y_ref = lower.triangularView<Eigen::Lower>().solve(b);
    EXPECT_LT((y - y_ref).norm() / y_ref.norm(), 1e-13);
    EXPECT_LT((lower * y - b).norm() / b.norm(), 1e-14);
    Matrix z = b;
    solve_lower_transpose_in_place(l, z);
    const Matrix z_ref = lower.transpose().triangularView<Eigen::Upper>().solve(b);
    EXPECT_LT((z - z_ref).norm() / z_ref.norm(), 1e-13);
    EXPECT_LT((lower.transpose() * z - b).norm() / b.norm(), 1e-14);
  }
}

TEST(CholeskySolve, SmallBlocksAndChunks) {
  const Index n = 101;
  const Matrix a = random_spd(n, 97);
  Matrix l = with_nan_upper(a);
  ASSERT_TRUE(cholesky_in_place(l).ok());
  const Matrix lower = lower_of(l);
  TestRng rng(98);
  // Chunks of 1…8 columns use the few-column kernels, wider ones Eigen's.
  for (cholesky_detail::SolveBlocking blocking :
       {cholesky_detail::SolveBlocking{1, 1}, {7, 3}, {16, 2}, {100, 4}, {101, 5}, {33, 6}, {40, 7}, {64, 8},
        {9, 9}, {500, 500}}) {
    SCOPED_TRACE("rows " + std::to_string(blocking.rows) + ", cols " + std::to_string(blocking.cols));
    const Matrix b = rng.matrix(n, 11);
    Matrix y = b;
    cholesky_detail::solve_lower(l.data(), n, n, y.data(), y.cols(), n, blocking);
    EXPECT_LT((lower * y - b).norm() / b.norm(), 1e-14);
    Matrix z = b;
    cholesky_detail::solve_lower_transpose(l.data(), n, n, z.data(), z.cols(), n, blocking);
    EXPECT_LT((lower.transpose() * z - b).norm() / b.norm(), 1e-14);
  }
}

TEST(CholeskySolve, VectorAndBlockRightHandSides) {
  const Index n = 640;
  const Matrix a = random_spd(n, 99);
  Matrix l = a;
  ASSERT_TRUE(cholesky_in_place(l).ok());
  TestRng rng(100);
  Vector v(n);
  for (Index i = 0; i < n; ++i) v(i) = rng.uniform();
  const Vector v0 = v;
  cholesky_solve_in_place(l, v);
  EXPECT_LT((a * v - v0).norm() / v0.norm(), 1e-13);
  // B as columns 2..6 of a taller matrix: rows outside must stay untouched.
  Matrix big = rng.matrix(n + 5, 8);
  const Matrix before = big;
  auto view = big.block(3, 2, n, 5);
  cholesky_solve_in_place(l, view);
  EXPECT_LT((a * big.block(3, 2, n, 5) - before.block(3, 2, n, 5)).norm() / before.block(3, 2, n, 5).norm(), 1e-13);
  big.block(3, 2, n, 5) = before.block(3, 2, n, 5);
  EXPECT_TRUE(bitwise_equal(big, before));
}

TEST(CholeskySolve, EmptyRightHandSideAndSizeErrors) {
  Matrix l = random_spd(10, 5);
  ASSERT_TRUE(cholesky_in_place(l).ok());
  Matrix empty(10, 0);
  EXPECT_NO_THROW(cholesky_solve_in_place(l, empty));
  Matrix wrong(9, 2);
  EXPECT_THROW(cholesky_solve_in_place(l, wrong), InvalidArgument);
  EXPECT_THROW(solve_lower_in_place(l, wrong), InvalidArgument);
  EXPECT_THROW(solve_lower_transpose_in_place(l, wrong), InvalidArgument);
  Matrix rectangular(10, 9);
  Matrix b(10, 1);
  EXPECT_THROW(cholesky_solve_in_place(rectangular, b), std::invalid_argument);
}

// ---- restore_lower_from_upper -------------------------------------------------

TEST(RestoreLowerFromUpper, MatchesANaiveLoop) {
  for (Index n : {1, 2, 63, 64, 65, 700}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    TestRng rng(200 + static_cast<std::uint64_t>(n));
    const Matrix m = rng.matrix(n, n);
    Vector d(n);
    for (Index i = 0; i < n; ++i) d(i) = rng.uniform();
    const double shift = 0.125;
    Matrix expected = m;
    for (Index j = 0; j < n; ++j) {
      for (Index i = j + 1; i < n; ++i) expected(i, j) = m(j, i);
      expected(j, j) = d(j) + shift;
    }
    Matrix w = m;
    restore_lower_from_upper(w, d, shift);
    EXPECT_TRUE(bitwise_equal(w, expected));
  }
}

TEST(RestoreLowerFromUpper, RefactorsForSeveralShifts) {
  // K in the strict upper triangle + its diagonal: restore, factor, solve;
  // again for the next λ. Each must equal a fresh factorization of K + λI.
  ThreadsGuard guard;
  const Index n = 900;
  const Matrix k = random_spd(n, 300, 0.0);
  const Vector diagonal = k.diagonal();
  Matrix work = k;
  TestRng rng(301);
  const Matrix b = rng.matrix(n, 2);
  for (double lambda : {1e-1, 1e-3, 1.0}) {
    SCOPED_TRACE("lambda = " + format_value(lambda));
    set_num_threads(lambda == 1e-3 ? 1 : 2);
    restore_lower_from_upper(work, diagonal, lambda);
    ASSERT_TRUE(cholesky_in_place(work).ok());
    Matrix fresh = k;
    fresh.diagonal().array() += lambda;
    ASSERT_TRUE(cholesky_in_place(fresh).ok());
    EXPECT_TRUE(bitwise_equal(lower_of(work), lower_of(fresh)));
    Matrix upper_k = k.triangularView<Eigen::StrictlyUpper>();
    Matrix upper_w = work.triangularView<Eigen::StrictlyUpper>();
    EXPECT_TRUE(bitwise_equal(upper_k, upper_w));
    Matrix x = b;
    cholesky_solve_in_place(work, x);
    Matrix shifted = k;
    shifted.diagonal().array() += lambda;
    EXPECT_LT((shifted * x - b).norm() / b.norm(), 1e-10);
  }
}

TEST(RestoreLowerFromUpper, RejectsBadArguments) {
  Matrix a(4, 4);
  Vector d(3);
  EXPECT_THROW(restore_lower_from_upper(a, d, 0.0), InvalidArgument);
  Vector d4 = Vector::Zero(4);
  EXPECT_THROW(restore_lower_from_upper(a, d4, kNaN), InvalidArgument);
  EXPECT_THROW(restore_lower_from_upper(a, d4, kInf), InvalidArgument);
  Matrix rectangular(4, 5);
  EXPECT_THROW(restore_lower_from_upper(rectangular, d4, 0.0), InvalidArgument);
}

// ---- names and argument checks ------------------------------------------------

TEST(CholeskyNames, RoundTripAndErrors) {
  for (CholeskyBackend b : kBackends) EXPECT_EQ(parse_cholesky_backend(to_string(b)), b);
  EXPECT_THROW(parse_cholesky_backend("recursive"), InvalidArgument);  // the first version's name, retired
  try {
    parse_cholesky_backend("cuda");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("tiled"), std::string::npos) << what;
    EXPECT_NE(what.find("'cuda'"), std::string::npos) << what;
  }
  Matrix rectangular(3, 4);
  EXPECT_THROW(cholesky_in_place(rectangular), InvalidArgument);
  EXPECT_EQ(CholeskyInfo{}.status, Status::NotComputed);
}

}  // namespace
}  // namespace dynkern
