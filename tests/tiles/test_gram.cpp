// The tile engine against naive double loops over the naive SPEC kernels, at
// sizes that are not multiples of the tile size, n = 1, tile sizes 1, 7, 128;
// bitwise determinism at 1 and 2 threads; gram_times against a dense K·V;
// for_each_row_block's coverage and order; argument validation.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/tiles/gram.hpp"
#include "kernels/reference.hpp"
#include "tiles/threshold.hpp"

namespace dynkern {
namespace {

using test::naive_gram;
using test::random_states;

bool bitwise_equal(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::equal(a.data(), a.data() + a.size(), b.data(), [](double x, double y) {
           return std::memcmp(&x, &y, sizeof x) == 0;
         });
}

double max_rel_err(const Matrix& got, const Matrix& ref) {
  return (got - ref).cwiseAbs().maxCoeff() / (1.0 + ref.cwiseAbs().maxCoeff());
}

TileOptions tiles(Index t) {
  TileOptions o;
  o.tile_size = t;
  return o;
}

// Restores the default thread count after each test.
class Gram : public ::testing::Test {
 protected:
  void TearDown() override { set_num_threads(0); }
};

TEST_F(Gram, SymmetricMatchesNaiveDoubleLoop) {
  for (int N : {1, 3, 7}) {
    for (const KernelParams& p : test::all_kernel_params(N, N == 3)) {
      const Kernel k(p);
      for (Index n : {1, 2, 13, 130}) {
        const Matrix X = random_states(n, N, 40 + n);
        const Matrix ref = naive_gram(p, X, X);
        const PointSet x = k.prepare(X);
        Matrix first;
        for (Index t : {1, 7, 128}) {
          const Matrix K = gram_symmetric(k, x, tiles(t));
          EXPECT_LE(max_rel_err(K, ref), 1e-12) << to_string(p.type) << " N=" << N << " n=" << n << " t=" << t;
          EXPECT_TRUE(bitwise_equal(K, K.transpose())) << "not exactly symmetric";
          // Entries do not depend on the tiling.
          if (t == 1) first = K;
          EXPECT_TRUE(bitwise_equal(K, first)) << "tile size changed the bits, t=" << t;
        }
      }
    }
  }
}

TEST_F(Gram, LargeFreshMatrixMatchesIntoAndNaive) {
  // n = 800: a 5 MB result, large enough for the huge-page hint of the
  // allocating functions; same bits as the _into variants, right values.
  const int N = 3;
  const Matrix X = random_states(800, N, 31);
  const Matrix Y = random_states(700, N, 32);
  for (const KernelParams& p : test::all_kernel_params(N)) {
    const Kernel k(p);
    const PointSet x = k.prepare(X);
    const PointSet y = k.prepare(Y);
    const Matrix K = gram_symmetric(k, x);
    Matrix into(800, 800);
    gram_symmetric_into(k, x, into);
    EXPECT_TRUE(bitwise_equal(K, into));
    const Matrix C = gram_cross(k, x, y);
    Matrix cinto(800, 700);
    gram_cross_into(k, x, y, cinto);
    EXPECT_TRUE(bitwise_equal(C, cinto));
    for (Index i : {0, 1, 399, 799}) {
      for (Index j : {0, 2, 555, 699}) {
        const double ref = test::naive_kernel(p, X.row(i).transpose(), X.row(j).transpose());
        EXPECT_NEAR(K(i, j), ref, 1e-12 * (1.0 + std::abs(ref)));
        const double cref = test::naive_kernel(p, X.row(i).transpose(), Y.row(j).transpose());
        EXPECT_NEAR(C(i, j), cref, 1e-12 * (1.0 + std::abs(cref)));
      }
    }
  }
}

TEST_F(Gram, SymmetricLowerOnlyLeavesUpperUntouched) {
  const int N = 3;
  const Matrix X = random_states(137, N, 3);
  for (const KernelParams& p : test::all_kernel_params(N)) {
    const Kernel k(p);
    const PointSet x = k.prepare(X);
    const Matrix full = gram_symmetric(k, x, tiles(7));
    // t = 200: one diagonal tile, computed in several column strips.
    for (Index t : {7, 200}) {
      // A block of a bigger matrix: the leading dimension differs from n.
      Matrix big = Matrix::Constant(150, 140, -5.0);
      gram_symmetric_into(k, x, big.block(4, 2, 137, 137), false, tiles(t));
      for (Index c = 0; c < 140; ++c) {
        for (Index r = 0; r < 150; ++r) {
          const bool inside = r >= 4 && r < 141 && c >= 2 && c < 139;
          if (inside && r - 4 >= c - 2) {
            EXPECT_EQ(big(r, c), full(r - 4, c - 2));
          } else {
            EXPECT_EQ(big(r, c), -5.0) << r << ", " << c << " t=" << t;
          }
        }
      }
    }
  }
}

TEST_F(Gram, CrossMatchesNaiveAndTransposedCross) {
  const int N = 7;
  for (const KernelParams& p : test::all_kernel_params(N, true)) {
    const Kernel k(p);
    for (auto [nx, ny] : std::vector<std::pair<Index, Index>>{{1, 1}, {1, 300}, {300, 1}, {129, 130}, {5, 9}}) {
      const Matrix X = random_states(nx, N, 7 + nx);
      const Matrix Y = random_states(ny, N, 900 + ny);
      const Matrix ref = naive_gram(p, X, Y);
      const PointSet x = k.prepare(X);
      const PointSet y = k.prepare(Y);
      for (Index t : {1, 7, 128}) {
        const Matrix K = gram_cross(k, x, y, tiles(t));
        EXPECT_LE(max_rel_err(K, ref), 1e-12) << to_string(p.type) << " " << nx << "x" << ny << " t=" << t;
        EXPECT_TRUE(bitwise_equal(K, gram_cross(k, y, x, tiles(t)).transpose()));
      }
    }
    // gram_cross(X, X) and gram_symmetric(X) hold the same bits.
    const PointSet x = k.prepare(random_states(77, N, 1));
    EXPECT_TRUE(bitwise_equal(gram_cross(k, x, x, tiles(16)), gram_symmetric(k, x, tiles(7))));
  }
}

TEST_F(Gram, BitwiseIdenticalAtOneAndTwoThreads) {
  const int N = 7;
  // Large enough to run in parallel (above the engine's serial threshold), not a tile multiple.
  const double min_entries = engine::kParallelMinEntries;
  const Index n = static_cast<Index>(std::sqrt(2.5 * min_entries)) + 13;  // n(n+1)/2 > threshold
  const Index m = static_cast<Index>(1.3 * min_entries / static_cast<double>(n)) + 5;
  ASSERT_GT(0.5 * n * (n + 1), min_entries);
  ASSERT_GT(static_cast<double>(n) * m, min_entries);
  const Matrix X = random_states(n, N, 1234);
  const Matrix Y = random_states(m, N, 4321);
  const Matrix V = random_states(m, 3, 55);  // m × 9
  // One row block: the products over column tiles run in parallel.
  const Index ms = static_cast<Index>(1.5 * min_entries / 100.0) + 3;
  const Matrix Xs = random_states(100, N, 99);
  const Matrix Vb = random_states(ms, 3, 56);
  const Matrix Yb = random_states(ms, N, 57);
  for (const KernelParams& p : test::all_kernel_params(N)) {
    const Kernel k(p);
    const PointSet x = k.prepare(X);
    const PointSet y = k.prepare(Y);
    const PointSet xs = k.prepare(Xs);
    const PointSet yb = k.prepare(Yb);
    std::vector<Matrix> results[2];
    for (int threads : {1, 2}) {
      set_num_threads(threads);
      ASSERT_EQ(num_threads(), threads);
      auto& r = results[threads - 1];
      r.push_back(gram_symmetric(k, x, tiles(64)));
      r.push_back(gram_cross(k, x, y, tiles(64)));
      r.push_back(gram_times(k, x, y, V, tiles(64)));
      r.push_back(gram_times(k, xs, yb, Vb, tiles(128)));
      Matrix streamed(X.rows(), Y.rows());
      for_each_row_block(
          k, x, y, n / 2 + 1, [&](Index r0, const MatrixCRef& b) { streamed.middleRows(r0, b.rows()) = b; }, tiles(64));
      r.push_back(streamed);
    }
    for (std::size_t i = 0; i < results[0].size(); ++i) {
      EXPECT_TRUE(bitwise_equal(results[0][i], results[1][i])) << to_string(p.type) << " result " << i;
    }
  }
}

TEST_F(Gram, TimesMatchesDenseProduct) {
  const int N = 3;
  for (const KernelParams& p : test::all_kernel_params(N)) {
    const Kernel k(p);
    for (auto [nx, ny] : std::vector<std::pair<Index, Index>>{{1, 1}, {1, 500}, {200, 1}, {150, 260}, {100, 1000}}) {
      const Matrix X = random_states(nx, N, 3 + nx);
      const Matrix Y = random_states(ny, N, 4 + ny);
      const Matrix V = random_states(ny, 2, 5 + ny).leftCols(5);  // ny × 5
      const Matrix dense = naive_gram(p, X, Y) * V;
      const PointSet x = k.prepare(X);
      const PointSet y = k.prepare(Y);
      for (Index t : {1, 7, 128}) {
        const Matrix KV = gram_times(k, x, y, V, tiles(t));
        EXPECT_LE(max_rel_err(KV, dense), 1e-12) << to_string(p.type) << " " << nx << "x" << ny << " t=" << t;
      }
      // gram_times_into overwrites whatever `out` held.
      Matrix out = Matrix::Constant(nx, 5, 1e300);
      gram_times_into(k, x, y, V, out);
      EXPECT_LE(max_rel_err(out, dense), 1e-12);
      // A single column of V and a strided view of V.
      const Matrix wide = random_states(ny, 3, 6);
      const Matrix one = gram_times(k, x, y, wide.middleCols(2, 1));
      EXPECT_LE(max_rel_err(one, naive_gram(p, X, Y) * wide.middleCols(2, 1)), 1e-12);
    }
  }
}

TEST_F(Gram, TimesWithEmptySets) {
  const Kernel k(RbfKernel(2, 1.0));
  const PointSet x = k.prepare(random_states(4, 2, 1));
  const PointSet none = k.prepare(Matrix(0, 6));
  const Matrix KV = gram_times(k, x, none, Matrix(0, 3));
  EXPECT_EQ(KV.rows(), 4);
  EXPECT_TRUE((KV.array() == 0.0).all());
  EXPECT_EQ(gram_times(k, none, x, Matrix::Ones(4, 3)).rows(), 0);
  EXPECT_EQ(gram_symmetric(k, none).size(), 0);
}

TEST_F(Gram, RowBlocksCoverAllRowsInOrder) {
  const int N = 2;
  const Matrix X = random_states(53, N, 8);
  const Matrix Y = random_states(29, N, 9);
  for (const KernelParams& p : test::all_kernel_params(N)) {
    const Kernel k(p);
    const PointSet x = k.prepare(X);
    const PointSet y = k.prepare(Y);
    const Matrix full = gram_cross(k, x, y);
    for (Index rows : {1, 7, 52, 53, 60}) {
      std::vector<Index> firsts;
      Matrix assembled = Matrix::Constant(53, 29, -1.0);
      for_each_row_block(k, x, y, rows, [&](Index r0, const MatrixCRef& b) {
        EXPECT_EQ(b.cols(), 29);
        EXPECT_EQ(b.rows(), std::min(rows, 53 - r0));
        firsts.push_back(r0);
        assembled.middleRows(r0, b.rows()) = b;
      });
      std::vector<Index> expected;
      for (Index r = 0; r < 53; r += rows) expected.push_back(r);
      EXPECT_EQ(firsts, expected) << "block rows " << rows;
      EXPECT_TRUE(bitwise_equal(assembled, full)) << "block rows " << rows;
    }
  }
}

TEST_F(Gram, InvalidArgumentsThrow) {
  const int N = 2;
  const Kernel pol(PolKernel(N, 1.0));
  const Kernel rbf(RbfKernel(N, 1.0));
  const PointSet x = pol.prepare(random_states(5, N, 1));
  const PointSet xr = rbf.prepare(random_states(5, N, 1));
  EXPECT_THROW(gram_symmetric(pol, x, tiles(0)), InvalidArgument);
  EXPECT_THROW(gram_symmetric(pol, x, tiles(-3)), InvalidArgument);
  EXPECT_THROW(gram_symmetric(pol, xr), InvalidArgument);  // rbf's 6 features, pol wants 8
  EXPECT_THROW(gram_cross(pol, x, xr), InvalidArgument);
  EXPECT_THROW(gram_times(pol, x, x, Matrix::Ones(4, 2)), InvalidArgument);
  Matrix wrong(5, 4);
  EXPECT_THROW(gram_symmetric_into(pol, x, wrong), InvalidArgument);
  EXPECT_THROW(gram_cross_into(pol, x, x, wrong), InvalidArgument);
  EXPECT_THROW(gram_times_into(pol, x, x, Matrix::Ones(5, 2), wrong), InvalidArgument);
  EXPECT_THROW(for_each_row_block(pol, x, x, 0, [](Index, const MatrixCRef&) {}), InvalidArgument);
  EXPECT_THROW(for_each_row_block(pol, x, xr, 2, [](Index, const MatrixCRef&) {}), InvalidArgument);
}

}  // namespace
}  // namespace dynkern
