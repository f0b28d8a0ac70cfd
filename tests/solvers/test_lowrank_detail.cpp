// Building blocks of the low-rank solvers against closed forms and dense
// references: the condition estimate that decides the Nyström formulation,
// and the panel-parallel symmetric rank update G += ZᵀZ.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <vector>

#include "dynkern/core/threads.hpp"
#include "solvers/lowrank_detail.hpp"
#include "solvers/products.hpp"

namespace dynkern {
namespace {

TEST(LowrankDetail, ConditionEstimateBracketsTheTrueConditionNumber) {
  // A = Q·diag(s)·Qᵀ with a known spectrum. The power-iteration part alone,
  // estimate / trace(A), must be within 10 % below λ_max(A⁻¹) = 1/s_min and
  // never above it; then 0.9·κ ≤ estimate ≤ m·κ follows from the trace.
  const Index m = 200;
  const Matrix q = Matrix::Random(m, m).householderQr().householderQ();
  struct Spectrum {
    const char* name;
    double kappa;
    bool dominant;  // one eigenvalue 1, the rest geometric in [1/κ, 0.1]: trace ≈ 3·λ_max
  };
  for (const Spectrum& c : {Spectrum{"identity", 1.0, false}, Spectrum{"geometric 1e3", 1e3, false},
                            Spectrum{"geometric 1e8", 1e8, false}, Spectrum{"geometric 1e13", 1e13, false},
                            Spectrum{"dominant 1e6", 1e6, true}, Spectrum{"dominant 1e10", 1e10, true}}) {
    Vector s(m);
    for (Index i = 0; i < m; ++i) {
      const double t = static_cast<double>(i) / static_cast<double>(m - 1);
      const double u = static_cast<double>(i - 1) / static_cast<double>(m - 2);
      s[i] = !c.dominant ? std::pow(c.kappa, -t) : i == 0 ? 1.0 : 0.1 * std::pow(10.0 / c.kappa, u);
    }
    const Matrix a = q * s.asDiagonal() * q.transpose();
    const Matrix l = a.llt().matrixL();
    const double est = detail::condition_estimate(l);
    const double inv_max = est / s.sum();  // the power-iteration estimate of λ_max(A⁻¹)
    const double truth = 1.0 / s.minCoeff();
    EXPECT_GE(inv_max, 0.9 * truth) << c.name;
    // Never above, up to the rounding of A itself (relative u·κ at s_min).
    const double kappa = s.maxCoeff() / s.minCoeff();
    EXPECT_LE(inv_max, truth * (1.0 + 1e-6 + 1e2 * 2.3e-16 * kappa)) << c.name;
    EXPECT_GE(est, 0.9 * kappa) << c.name;
    EXPECT_LE(est, static_cast<double>(m) * kappa * (1.0 + 1e-6 + 1e2 * 2.3e-16 * kappa)) << c.name;
  }
}

TEST(LowrankDetail, GramUpdateEqualsDenseProductAndIsThreadIndependent) {
  // add_gram_tn (fixed column panels) against Eigen's ZᵀZ, at sizes around
  // the panel widths; bitwise equal at 1 and 2 threads.
  for (Index p : {Index{1}, Index{40}, Index{130}, Index{256}, Index{257}, Index{700}, Index{1100}}) {
    const Matrix z = Matrix::Random(333, p);
    const Matrix g0 = Matrix::Random(p, p);
    Matrix g1 = g0;
    set_num_threads(1);
    detail::add_gram_tn(g1, z);
    Matrix g2 = g0;
    set_num_threads(2);
    detail::add_gram_tn(g2, z);
    set_num_threads(0);
    const Matrix ref = g0 + z.transpose() * z;
    const Matrix lower_err = (g1 - ref).triangularView<Eigen::Lower>();
    EXPECT_LT(lower_err.cwiseAbs().maxCoeff(), 1e-12 * ref.cwiseAbs().maxCoeff()) << p;
    const Matrix upper_diff = (g1 - g0).triangularView<Eigen::StrictlyUpper>();
    EXPECT_EQ(upper_diff.cwiseAbs().maxCoeff(), 0.0) << p;  // strict upper triangle untouched
    EXPECT_EQ(0, std::memcmp(g1.data(), g2.data(), sizeof(double) * static_cast<std::size_t>(g1.size()))) << p;
  }
}

}  // namespace
}  // namespace dynkern
