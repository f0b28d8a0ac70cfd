// The four kernels against naive scalar implementations of SPEC §2, pol
// against its explicit feature map, positive semi-definiteness, the mkl
// trace scale, and parameter validation.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/symmetric_eigen.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "kernels/reference.hpp"
#include "kernels/simd.hpp"

namespace dynkern {
namespace {

using test::naive_kernel;
using test::random_states;

// K(a, b) through the kernel's own tile routine, one tile covering everything.
Matrix tile_of(const Kernel& k, const PointSet& a, const PointSet& b) {
  Matrix out(a.size(), b.size());
  k.tile(a, 0, a.size(), b, 0, b.size(), out.data(), out.rows());
  return out;
}

void expect_close_to_naive(const KernelParams& p, const Matrix& X, const Matrix& Y, const Matrix& K,
                           double tol = 1e-12) {
  ASSERT_EQ(K.rows(), X.rows());
  ASSERT_EQ(K.cols(), Y.rows());
  for (Index i = 0; i < X.rows(); ++i) {
    for (Index j = 0; j < Y.rows(); ++j) {
      const double ref = naive_kernel(p, X.row(i).transpose(), Y.row(j).transpose());
      ASSERT_NEAR(K(i, j), ref, tol * (1.0 + std::abs(ref)))
          << to_string(p.type) << " N=" << p.dof << " entry (" << i << ", " << j << ")";
    }
  }
}

// ---- each kernel against its naive formula -------------------------------

struct Shape {
  Index rows;
  Index cols;
};

TEST(Kernels, TileMatchesNaiveFormulaForEveryKernelDofAndShape) {
  // Shapes exercise full and partial SIMD panels, the column-block remainder
  // and the transposed path (fewer rows than lanes).
  const std::vector<Shape> shapes = {{1, 1}, {1, 37}, {3, 2}, {5, 30}, {13, 29}, {64, 8}, {17, 1}};
  for (int N : {1, 2, 3, 7}) {
    for (bool ignore : {false, true}) {
      for (const KernelParams& p : test::all_kernel_params(N, ignore)) {
        const Kernel k(p);
        for (const Shape& s : shapes) {
          const Matrix X = random_states(s.rows, N, 11 + s.rows);
          const Matrix Y = random_states(s.cols, N, 97 + s.cols);
          expect_close_to_naive(p, X, Y, tile_of(k, k.prepare(X), k.prepare(Y)));
        }
      }
    }
  }
}

TEST(Kernels, SubTileWritesOnlyItsRangeWithLeadingDimension) {
  const int N = 3;
  const Matrix X = random_states(20, N, 5);
  const Matrix Y = random_states(15, N, 6);
  for (const KernelParams& p : test::all_kernel_params(N)) {
    const Kernel k(p);
    const PointSet a = k.prepare(X);
    const PointSet b = k.prepare(Y);
    const Index ld = 30;
    Matrix out = Matrix::Constant(ld, 10, -777.0);
    k.tile(a, 4, 15, b, 3, 12, out.data(), ld);  // 11 × 9 tile
    for (Index c = 0; c < 10; ++c) {
      for (Index r = 0; r < ld; ++r) {
        if (r < 11 && c < 9) {
          const double ref = naive_kernel(p, X.row(4 + r).transpose(), Y.row(3 + c).transpose());
          EXPECT_NEAR(out(r, c), ref, 1e-12 * (1.0 + std::abs(ref)));
        } else {
          EXPECT_EQ(out(r, c), -777.0) << "wrote outside the tile at " << r << ", " << c;
        }
      }
    }
  }
}

TEST(Kernels, EntriesAreBitwiseSymmetricAndPositionIndependent) {
  const int N = 7;
  const Matrix X = random_states(41, N, 21);
  const Matrix Y = random_states(23, N, 22);
  for (const KernelParams& p : test::all_kernel_params(N)) {
    const Kernel k(p);
    const PointSet a = k.prepare(X);
    const PointSet b = k.prepare(Y);
    const Matrix kab = tile_of(k, a, b);
    const Matrix kba = tile_of(k, b, a);
    EXPECT_TRUE((kab.array() == kba.transpose().array()).all()) << to_string(p.type);
    // One entry at a time (1 × 1 tiles: padded panels) gives the same bits.
    for (Index i = 0; i < X.rows(); i += 5) {
      for (Index j = 0; j < Y.rows(); j += 3) {
        double one = 0.0;
        k.tile(a, i, i + 1, b, j, j + 1, &one, 1);
        EXPECT_EQ(one, kab(i, j)) << to_string(p.type) << " (" << i << ", " << j << ")";
      }
    }
  }
}

TEST(Kernels, DiagonalMatchesNaive) {
  for (int N : {1, 3, 7}) {
    const Matrix X = random_states(9, N, 300 + N);
    for (bool ignore : {false, true}) {
      for (const KernelParams& p : test::all_kernel_params(N, ignore)) {
        const Kernel k(p);
        const PointSet a = k.prepare(X);
        for (Index i = 0; i < X.rows(); ++i) {
          const double ref = naive_kernel(p, X.row(i).transpose(), X.row(i).transpose());
          EXPECT_NEAR(k.diagonal(a, i), ref, 1e-13 * (1.0 + std::abs(ref))) << to_string(p.type);
        }
      }
    }
  }
}

TEST(Kernels, GaussianDiagonalIsExactlyOneAndDuplicatesGiveOne) {
  const int N = 7;
  Matrix X = random_states(12, N, 8);
  X.row(7) = X.row(2);  // a duplicate sample
  for (const KernelParams& p : test::all_kernel_params(N)) {
    if (p.type != KernelType::Rbf && p.type != KernelType::Rbfs) continue;
    const Kernel k(p);
    const Matrix K = tile_of(k, k.prepare(X), k.prepare(X));
    for (Index i = 0; i < X.rows(); ++i) EXPECT_EQ(K(i, i), 1.0);
    EXPECT_EQ(K(2, 7), 1.0);
    EXPECT_TRUE((K.row(2).array() == K.row(7).array()).all());
  }
}

TEST(Kernels, FarApartPointsUnderflowLikeTheNaiveFormula) {
  const int N = 2;
  Matrix X(2, 3 * N);
  X << 0, 0, 0, 0, 0, 0,  //
      0, 0, 30, 30, 40, 40;
  KernelParams p;
  p.type = KernelType::Rbf;
  p.dof = N;
  for (double sigma : {1.0, 3.0, 5.0, 1e-3}) {
    p.sigma = sigma;
    const Kernel k(p);
    const Matrix K = tile_of(k, k.prepare(X), k.prepare(X));
    const double ref = naive_kernel(p, X.row(0).transpose(), X.row(1).transpose());
    EXPECT_NEAR(K(0, 1), ref, 1e-12 * ref + 1e-300) << "sigma " << sigma;
    EXPECT_GE(K(0, 1), 0.0);
  }
}

TEST(Kernels, PolWithHugeSigmaStaysFinite) {
  // (1+σ)^N overflows here: the tile scales every factor instead.
  const int N = 7;
  const Matrix X = random_states(10, N, 44);
  for (double sigma : {1e40, 1e60, 1e300}) {
    KernelParams p;
    p.type = KernelType::Pol;
    p.dof = N;
    p.sigma = sigma;
    const Kernel k(p);
    const Matrix K = tile_of(k, k.prepare(X), k.prepare(X));
    EXPECT_TRUE(K.allFinite()) << sigma;
    expect_close_to_naive(p, X, X, K, 1e-11);
  }
}

// ---- pol against its explicit feature map (SPEC §2) -----------------------

// u_i(q) = (cos q_i, sin q_i, √σ)/√(1+σ); Φ = ⊗_i u_i over the used joints with
// its all-√σ component replaced by 1.
Eigen::VectorXd phi(const Eigen::VectorXd& x, int N, double sigma, const std::vector<int>& ignored) {
  Eigen::VectorXd out = Eigen::VectorXd::Ones(1);
  const double r = 1.0 / std::sqrt(1.0 + sigma);
  for (int i = 0; i < N; ++i) {
    if (test::is_ignored(ignored, i)) continue;
    const double u[3] = {std::cos(x(i)) * r, std::sin(x(i)) * r, std::sqrt(sigma) * r};
    Eigen::VectorXd next(out.size() * 3);
    for (Index a = 0; a < out.size(); ++a) {
      for (int b = 0; b < 3; ++b) next(a * 3 + b) = out(a) * u[b];
    }
    out = next;
  }
  out(out.size() - 1) = 1.0;  // index (2, 2, …, 2): the all-√σ component
  return out;
}

Eigen::VectorXd kron(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  Eigen::VectorXd out(a.size() * b.size());
  for (Index i = 0; i < a.size(); ++i) out.segment(i * b.size(), b.size()) = a(i) * b;
  return out;
}

// F(x) = [ (q̈/√N) ⊗ Φ⊗Φ ; (q̇⊗q̇/N) ⊗ Φ⊗Φ ; Φ without its constant component ].
Eigen::VectorXd pol_features(const Eigen::VectorXd& x, int N, double sigma, const std::vector<int>& ignored) {
  const Eigen::VectorXd p = phi(x, N, sigma, ignored);
  const Eigen::VectorXd pp = kron(p, p);
  const Eigen::VectorXd qd = x.segment(N, N);
  const Eigen::VectorXd qdd = x.segment(2 * N, N);
  const Eigen::VectorXd acc = kron(qdd / std::sqrt(static_cast<double>(N)), pp);
  const Eigen::VectorXd vel = kron(kron(qd, qd) / static_cast<double>(N), pp);
  Eigen::VectorXd out(acc.size() + vel.size() + p.size() - 1);
  out << acc, vel, p.head(p.size() - 1);
  return out;
}

TEST(Kernels, PolEqualsInnerProductOfExplicitFeatureMap) {
  struct Case {
    int N;
    std::vector<int> ignored;
  };
  const std::vector<Case> cases = {{1, {}}, {2, {}}, {3, {}}, {2, {1}}, {3, {1}}, {3, {2}}, {1, {1}}, {2, {1, 2}}};
  for (const Case& c : cases) {
    for (double sigma : {0.1, 1.0, 4.0}) {
      const PolKernel k(c.N, sigma, JointSelection(c.N, c.ignored));
      const Matrix X = random_states(6, c.N, 1000 + c.N);
      const Matrix Y = random_states(5, c.N, 2000 + c.N);
      const Matrix K = tile_of(Kernel(k), k.prepare(X), k.prepare(Y));
      for (Index i = 0; i < X.rows(); ++i) {
        const Eigen::VectorXd fx = pol_features(X.row(i).transpose(), c.N, sigma, c.ignored);
        for (Index j = 0; j < Y.rows(); ++j) {
          const Eigen::VectorXd fy = pol_features(Y.row(j).transpose(), c.N, sigma, c.ignored);
          const double ref = fx.dot(fy);
          EXPECT_NEAR(K(i, j), ref, 1e-12 * (1.0 + std::abs(ref)))
              << "N=" << c.N << " sigma=" << sigma << " ignored=" << c.ignored.size();
        }
      }
      // k_σ itself is ⟨Φ, Φ'⟩: check the kernel's building block directly too.
      const Eigen::VectorXd p0 = phi(X.row(0).transpose(), c.N, sigma, c.ignored);
      const Eigen::VectorXd p1 = phi(Y.row(0).transpose(), c.N, sigma, c.ignored);
      EXPECT_NEAR(p0.dot(p1), test::naive_k_sigma(X.row(0).transpose(), Y.row(0).transpose(), c.N, sigma, c.ignored),
                  1e-13);
    }
  }
}

TEST(Kernels, IgnoredJointAngleDoesNotChangeAnyKernel) {
  const int N = 3;
  const Matrix X = random_states(8, N, 61);
  Matrix X2 = X;
  X2.col(0) = random_states(8, N, 62).col(0);  // different q1, same everything else
  for (const KernelParams& p : test::all_kernel_params(N, true)) {
    const Kernel k(p);
    EXPECT_TRUE((tile_of(k, k.prepare(X), k.prepare(X)).array() == tile_of(k, k.prepare(X2), k.prepare(X)).array()).all())
        << to_string(p.type);
  }
  // Without the selection q1 matters.
  const Kernel k(test::all_kernel_params(N, false)[0]);
  EXPECT_FALSE((tile_of(k, k.prepare(X), k.prepare(X)).array() == tile_of(k, k.prepare(X2), k.prepare(X)).array()).all());
}

// ---- positive semi-definiteness ---------------------------------------------

TEST(Kernels, GramMatricesArePositiveSemiDefinite) {
  for (int N : {2, 7}) {
    const Matrix X = random_states(150, N, 77 + N);
    for (bool ignore : {false, true}) {
      for (const KernelParams& p : test::all_kernel_params(N, ignore)) {
        const Kernel k(p);
        const PointSet a = k.prepare(X);
        const Matrix K = tile_of(k, a, a);
        const dynkern::detail::SymmetricEigen<Matrix> eig = dynkern::detail::symmetric_eigen<Matrix>(K, false);
        ASSERT_TRUE(eig.converged);
        EXPECT_GE(eig.values.minCoeff(), -1e-10 * K.trace()) << to_string(p.type) << " N=" << N;
      }
    }
  }
}

// ---- mkl trace scale ----------------------------------------------------------

TEST(Kernels, MklTraceScaleIsNOverNaivePolTrace) {
  const int N = 4;
  const Matrix X = random_states(57, N, 303);
  for (bool ignore : {false, true}) {
    const JointSelection joints(N, ignore ? std::vector<int>{1, 3} : std::vector<int>{});
    const MklKernel mkl(N, 0.8, 2.0, 0.4, joints);
    EXPECT_EQ(mkl.trace_scale(), 1.0);
    const PointSet a = mkl.prepare(X);
    double trace = 0.0;
    for (Index i = 0; i < X.rows(); ++i) {
      trace += test::naive_pol(X.row(i).transpose(), X.row(i).transpose(), N, 0.8, joints.ignored());
    }
    const double expected = static_cast<double>(X.rows()) / trace;
    EXPECT_NEAR(mkl.trace_scale_of(a), expected, 1e-13 * expected);
    const MklKernel fitted = mkl.with_trace_scale_of(a);
    EXPECT_NEAR(fitted.trace_scale(), expected, 1e-13 * expected);
    // The fitted kernel's Gram has the trace n·δ·(s·tr K_pol/n) + n(1 − δ) = n.
    const Matrix K = tile_of(Kernel(fitted), a, a);
    EXPECT_NEAR(K.trace(), static_cast<double>(X.rows()), 1e-10 * X.rows());
    // Kernel::fitted_to does the same; other kernels come back unchanged.
    const Kernel via = Kernel(mkl).fitted_to(a);
    EXPECT_EQ(via.params().trace_scale, fitted.trace_scale());
    const Kernel rbf = Kernel(RbfKernel(N, 1.5));
    EXPECT_EQ(rbf.fitted_to(rbf.prepare(X)).params().sigma, 1.5);
  }
  EXPECT_THROW(MklKernel(N, 1, 1, 0.5).trace_scale_of(PointSet{Matrix(0, 4 * N)}), InvalidArgument);
}

TEST(Kernels, MklWithExtremeDeltaIsItsParts) {
  const int N = 3;
  const Matrix X = random_states(19, N, 5);
  const Matrix Y = random_states(11, N, 6);
  const PolKernel pol(N, 0.9);
  const RbfsKernel rbfs(N, 1.7);
  const MklKernel all_pol(N, 0.9, 1.7, 1.0, JointSelection(N), 0.5);
  const MklKernel all_rbfs(N, 0.9, 1.7, 0.0, JointSelection(N), 0.5);
  const PointSet a = pol.prepare(X);
  const PointSet b = pol.prepare(Y);
  const Matrix kp = tile_of(Kernel(pol), a, b);
  const Matrix kr = tile_of(Kernel(rbfs), a, b);
  EXPECT_LE((tile_of(Kernel(all_pol), a, b) - 0.5 * kp).cwiseAbs().maxCoeff(), 1e-13 * kp.cwiseAbs().maxCoeff());
  EXPECT_LE((tile_of(Kernel(all_rbfs), a, b) - kr).cwiseAbs().maxCoeff(), 1e-14);
}

// ---- the Kernel wrapper --------------------------------------------------------

TEST(Kernels, ParamsRoundTripAndDescribe) {
  for (const KernelParams& p : test::all_kernel_params(5, true)) {
    const Kernel k(p);
    const KernelParams q = k.params();
    EXPECT_EQ(q.type, p.type);
    EXPECT_EQ(q.dof, 5);
    EXPECT_EQ(q.sigma, p.sigma);
    EXPECT_EQ(q.ignore_q, p.ignore_q);
    if (p.type == KernelType::Mkl) {
      EXPECT_EQ(q.sigma_rbfs, p.sigma_rbfs);
      EXPECT_EQ(q.delta, p.delta);
      EXPECT_EQ(q.trace_scale, p.trace_scale);
    }
    EXPECT_EQ(parse_kernel_type(to_string(p.type)), p.type);
    EXPECT_NE(k.describe().find(to_string(p.type)), std::string::npos);
    EXPECT_NE(k.describe().find("ignore_q=1"), std::string::npos);
    EXPECT_GT(k.flops_per_entry(), 0.0);
  }
  EXPECT_THROW(parse_kernel_type("gauss"), InvalidArgument);
}

TEST(Kernels, FeatureLayouts) {
  const int N = 3;
  const Matrix X = random_states(4, N, 9);
  const JointSelection joints(N, {2});
  const PointSet pol = PolKernel(N, 1.0, joints).prepare(X);
  ASSERT_EQ(pol.features.cols(), 2 * 2 + 2 * N);
  EXPECT_EQ(pol.features(1, 0), std::cos(X(1, 0)));
  EXPECT_EQ(pol.features(1, 1), std::cos(X(1, 2)));
  EXPECT_EQ(pol.features(1, 2), std::sin(X(1, 0)));
  EXPECT_EQ(pol.features(1, 3), std::sin(X(1, 2)));
  EXPECT_TRUE((pol.features.rightCols(2 * N).array() == X.rightCols(2 * N).array()).all());
  const PointSet rbf = RbfKernel(N, 1.0, joints).prepare(X);
  ASSERT_EQ(rbf.features.cols(), 2 + 2 * N);
  EXPECT_TRUE((rbf.features.col(0).array() == X.col(0).array()).all());
  EXPECT_TRUE((rbf.features.col(1).array() == X.col(2).array()).all());
  EXPECT_EQ(Kernel(RbfsKernel(N, 1.0, joints)).feature_count(), pol.features.cols());
}

TEST(Kernels, PrepareIntoReusesStorage) {
  const int N = 7;
  const RbfsKernel k(N, 1.0);
  PointSet p = k.prepare(random_states(3, N, 1));
  const double* data = p.features.data();
  const Matrix X = random_states(3, N, 2);
  k.prepare_into(X, p);
  EXPECT_EQ(p.features.data(), data);
  EXPECT_EQ(p.features(2, 0), std::cos(X(2, 0)));
}

// ---- validation -------------------------------------------------------------

template <class F>
void expect_invalid(F&& f, const char* what) {
  try {
    f();
    ADD_FAILURE() << what << ": no exception";
  } catch (const InvalidArgument& e) {
    const std::invalid_argument& base = e;  // derives from std::invalid_argument
    EXPECT_NE(std::string(base.what()).find("expected"), std::string::npos) << e.what();
  } catch (...) {
    ADD_FAILURE() << what << ": wrong exception type";
  }
}

TEST(Kernels, InvalidParametersThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {0.0, -1.0, nan, inf, -inf}) {
    expect_invalid([&] { PolKernel(3, bad); }, "pol sigma");
    expect_invalid([&] { RbfKernel(3, bad); }, "rbf sigma");
    expect_invalid([&] { RbfsKernel(3, bad); }, "rbfs sigma");
    expect_invalid([&] { MklKernel(3, bad, 1.0, 0.5); }, "mkl sigma_pol");
    expect_invalid([&] { MklKernel(3, 1.0, bad, 0.5); }, "mkl sigma_rbfs");
    expect_invalid([&] { MklKernel(3, 1.0, 1.0, 0.5, JointSelection(3), bad); }, "mkl trace_scale");
  }
  for (double bad : {-1e-12, 1.0 + 1e-12, -1.0, 2.0, nan, inf}) {
    expect_invalid([&] { MklKernel(3, 1.0, 1.0, bad); }, "mkl delta");
  }
  MklKernel(3, 1.0, 1.0, 0.0);  // the ends of [0, 1] are valid
  MklKernel(3, 1.0, 1.0, 1.0);
  for (const std::vector<int>& bad : std::vector<std::vector<int>>{{0}, {4}, {-1}, {2, 2}, {1, 5}}) {
    expect_invalid([&] { JointSelection(3, bad); }, "ignore_q");
    KernelParams p;
    p.dof = 3;
    p.ignore_q = bad;
    expect_invalid([&] { Kernel k(p); }, "KernelParams ignore_q");
  }
  expect_invalid([] { PolKernel(0, 1.0); }, "dof 0");
  expect_invalid([] { RbfKernel(3, 1.0, JointSelection(2)); }, "selection for other dof");
  KernelParams p;
  p.dof = 0;
  expect_invalid([&] { Kernel k(p); }, "KernelParams dof 0");
}

TEST(Kernels, WrongInputColumnsOrNonFiniteInputThrow) {
  const int N = 3;
  for (const KernelParams& p : test::all_kernel_params(N)) {
    const Kernel k(p);
    expect_invalid([&] { k.prepare(Matrix::Zero(4, 3 * N - 1)); }, "too few columns");
    expect_invalid([&] { k.prepare(Matrix::Zero(4, 3 * N + 1)); }, "too many columns");
    Matrix X = random_states(4, N, 3);
    X(2, 5) = std::numeric_limits<double>::quiet_NaN();
    expect_invalid([&] { k.prepare(X); }, "NaN input");
    X(2, 5) = std::numeric_limits<double>::infinity();
    expect_invalid([&] { k.prepare(X); }, "Inf input");
    PointSet out;
    expect_invalid([&] { k.prepare_into(X, out); }, "Inf input prepare_into");
    EXPECT_EQ(k.prepare(Matrix(0, 3 * N)).size(), 0);  // no samples is fine
  }
}

}  // namespace
}  // namespace dynkern

// ---- the vectorised exp the Gaussian kernels use ------------------------------

namespace dynkern {
namespace {

// GCC 12 warns (-Wuninitialized) inside its own AVX-512 rounding intrinsics
// when xsimd's exp is inlined here; a known false positive.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
TEST(Kernels, VectorExpIsWithinTwoUlpOfStdExp) {
  // The Gaussian arguments −d²/(2σ) ≤ 0; results below the normal range are
  // compared absolutely.
  test::TestRng rng(17);
  double worst_ulp = 0.0;
  for (int s = 0; s < 200000; ++s) {
    alignas(64) double x[detail::kLanes];
    alignas(64) double y[detail::kLanes];
    for (Index l = 0; l < detail::kLanes; ++l) x[l] = s < 1000 ? -1e-3 * rng.uniform(0, 1) : rng.uniform(-745.0, 0.0);
    xsimd::exp(detail::Vec::load_aligned(x)).store_aligned(y);
    for (Index l = 0; l < detail::kLanes; ++l) {
      const double ref = std::exp(x[l]);
      if (ref < std::numeric_limits<double>::min()) {
        EXPECT_LE(std::abs(y[l] - ref), std::numeric_limits<double>::min()) << x[l];
        continue;
      }
      worst_ulp = std::max(worst_ulp, std::abs(y[l] - ref) / (std::nextafter(ref, 2 * ref) - ref));
    }
  }
  EXPECT_LE(worst_ulp, 2.0);
  RecordProperty("worst_ulp", std::to_string(worst_ulp));
  std::printf("xsimd exp: worst %.2f ulp against std::exp on [-745, 0]\n", worst_ulp);
}
#pragma GCC diagnostic pop

}  // namespace
}  // namespace dynkern
