// The physically consistent fit on the closed-form planar arm: exact
// least-squares predictions when a consistent completion exists; otherwise a
// consistent fit checked against an active-set reference and the KKT
// conditions of the constrained problem, computed here independently.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/symmetric_eigen.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/identification/base_parameters.hpp"
#include "dynkern/identification/normal_equations.hpp"
#include "dynkern/identification/parameter_fit.hpp"
#include "identification/planar_arm.hpp"
#include "identification/pseudo_inertia.hpp"

namespace {

using dynkern::BaseParameters;
using dynkern::Index;
using dynkern::LeastSquaresProblem;
using dynkern::Matrix;
using dynkern::MeanTerms;
using dynkern::ParameterFit;
using dynkern::ParameterLayout;
using dynkern::Vector;
using dynkern::testing::PlanarArm;

Eigen::Matrix4d pseudo(const Vector& p) { return dynkern::testing::pseudo_inertia(p); }

double min_eigenvalue(const Vector& link) {
  return dynkern::detail::symmetric_eigen<Eigen::Matrix4d>(pseudo(link)).values(0);
}

struct Problem {
  PlanarArm arm;
  Matrix x, tau, y;
  LeastSquaresProblem ls;
  BaseParameters base;
};

Problem make_problem(const Vector& pi, Index n, double noise, std::uint64_t seed, const std::vector<Index>& columns) {
  Problem p;
  p.x = dynkern::testing::planar_states(n, seed);
  p.tau = dynkern::testing::planar_torques(p.arm, p.x, pi, noise, seed + 1);
  const Matrix full = p.arm.stacked(p.x);
  p.y = full(Eigen::all, columns);
  dynkern::NormalEquations ne(2, static_cast<Index>(columns.size()));
  ne.add(p.y, p.tau);
  p.ls = ne.stacked();
  p.base = dynkern::find_base_parameters(p.arm.stacked(dynkern::testing::planar_states(100, seed + 2))(Eigen::all, columns));
  return p;
}

std::vector<Index> all_columns() { return MeanTerms{}.columns(2); }

Vector stacked_tau(const Matrix& tau) {
  Vector t(tau.size());
  for (Index s = 0; s < tau.rows(); ++s) t.segment(2 * s, 2) = tau.row(s).transpose();
  return t;
}

void expect_consistent(const ParameterFit& fit) {
  ASSERT_EQ(fit.link_consistent.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(fit.link_consistent[static_cast<std::size_t>(i)]) << "link " << i + 1;
    EXPECT_GE(min_eigenvalue(fit.parameters.segment(10 * i, 10)), 0.0) << "link " << i + 1;
  }
  for (int j = 0; j < 2; ++j) {
    EXPECT_GE(fit.parameters(20 + 3 * j), 0.0) << "viscous " << j + 1;
    EXPECT_GE(fit.parameters(21 + 3 * j), 0.0) << "coulomb " << j + 1;
  }
}

// Predictions Y·π against the least-squares ones Y_B·β̂, relative.
double prediction_gap(const Problem& p, const ParameterFit& fit) {
  const Vector ls = p.y(Eigen::all, p.base.independent) * fit.least_squares.beta;
  return (p.y * fit.parameters - ls).norm() / ls.norm();
}

class ConsistentRobot : public ::testing::TestWithParam<double> {};

TEST_P(ConsistentRobot, CompletionKeepsLeastSquaresPredictionsExactly) {
  const double noise = GetParam();
  for (std::uint64_t seed : {31u, 32u, 33u}) {
    const Vector pi = dynkern::testing::random_planar_parameters(seed);
    const Problem p = make_problem(pi, 200, noise, seed * 10, all_columns());
    const ParameterLayout layout = ParameterLayout::standard(2, MeanTerms{});
    const ParameterFit fit = dynkern::fit_parameters(p.ls, p.base, layout);
    ASSERT_EQ(fit.status, dynkern::Status::Successful) << fit.message;
    EXPECT_EQ(fit.outcome, dynkern::ConsistencyOutcome::Completion);
    expect_consistent(fit);
    EXPECT_LT(prediction_gap(p, fit), 1e-12) << "seed " << seed;
    EXPECT_LT((fit.base_values - fit.least_squares.beta).norm(), 1e-12 * fit.least_squares.beta.norm());
    // Without the constraint the same least squares may complete inconsistently,
    // but predicts identically.
    dynkern::ParameterFitOptions none;
    none.consistency = dynkern::MeanConsistency::None;
    const ParameterFit plain = dynkern::fit_parameters(p.ls, p.base, layout, none);
    EXPECT_EQ(plain.outcome, dynkern::ConsistencyOutcome::NotRequested);
    EXPECT_LT(prediction_gap(p, plain), 1e-12);
    if (noise == 0.0) {
      EXPECT_LT((p.y * fit.parameters - stacked_tau(p.tau)).norm(), 1e-9 * p.tau.norm());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(NoiseFreeAndNoisy, ConsistentRobot, ::testing::Values(0.0, 0.05));

// The completion closest to nominal parameters that are themselves a
// consistent completion is those parameters.
TEST(ParameterFit, CompletionClosestToNominalIsTheNominal) {
  const Vector pi = dynkern::testing::random_planar_parameters(41);
  const Problem p = make_problem(pi, 150, 0.0, 410, all_columns());
  dynkern::ParameterFitOptions o;
  o.nominal = pi;
  const ParameterFit fit = dynkern::fit_parameters(p.ls, p.base, ParameterLayout::standard(2, MeanTerms{}), o);
  ASSERT_EQ(fit.outcome, dynkern::ConsistencyOutcome::Completion);
  EXPECT_LT((fit.parameters - pi).norm(), 1e-6 * pi.norm());
  EXPECT_LT(prediction_gap(p, fit), 1e-12);
}

// A negative viscous coefficient (everything else consistent): the
// constrained optimum has b1 = 0 and the others at their least squares with
// b1 held at 0 — valid by KKT when that point is consistent and the
// gradient in b1 there is ≥ 0 (both checked).
TEST(ParameterFit, NegativeViscousFrictionIsClampedAtTheConstrainedOptimum) {
  Vector pi = dynkern::testing::random_planar_parameters(51);
  pi(20) = -0.05;
  pi(21) = 0.8;
  const Problem p = make_problem(pi, 300, 0.0, 510, all_columns());
  const ParameterLayout layout = ParameterLayout::standard(2, MeanTerms{});
  const ParameterFit fit = dynkern::fit_parameters(p.ls, p.base, layout);
  ASSERT_EQ(fit.status, dynkern::Status::Successful) << fit.message;
  EXPECT_EQ(fit.outcome, dynkern::ConsistencyOutcome::Constrained);
  expect_consistent(fit);

  std::vector<Index> without_b1;
  for (Index k = 0; k < 26; ++k) {
    if (k != 20) without_b1.push_back(k);
  }
  const Problem r = make_problem(pi, 300, 0.0, 510, without_b1);
  dynkern::MeanTerms terms;
  ParameterLayout reduced = ParameterLayout::standard(2, terms);
  reduced.parameters = 25;
  reduced.names.erase(reduced.names.begin() + 20);
  reduced.nonnegative = {20, 22, 23};  // c1, b2, c2 after removing b1
  const ParameterFit ref = dynkern::fit_parameters(r.ls, r.base, reduced);
  ASSERT_EQ(ref.outcome, dynkern::ConsistencyOutcome::Completion) << "the reference is not interior";
  const Vector ref_pred = r.y * ref.parameters;
  Vector ref_full = Vector::Zero(26);
  ref_full(without_b1) = ref.parameters;
  const double grad_b1 = p.y.col(20).dot(p.y * ref_full - stacked_tau(p.tau));
  ASSERT_GT(grad_b1, 0.0) << "b1 = 0 is not the active bound at the reference";
  EXPECT_LT((p.y * fit.parameters - ref_pred).norm(), 1e-6 * ref_pred.norm());
  EXPECT_NEAR(fit.parameters(20), 0.0, 1e-9);
  EXPECT_GT(fit.residual_sum_of_squares, fit.least_squares.residual_sum_of_squares);
}

// KKT of min f(π) s.t. J_i(π) ⪰ 0, b, c ≥ 0 at the returned π: ∇f = Σ_i
// 𝒜_iᵀ(Λ_i) + Σ μ_k e_k with Λ_i = V_i Z_i V_iᵀ ⪰ 0 on the near-null space V_i
// of J_i (complementarity) and μ ≥ 0 on the active bounds. Z and μ are
// fitted by least squares; returns the relative stationarity residual and
// the smallest eigenvalue of the Z_i and μ (dual feasibility).
std::pair<double, double> kkt_residual(const Problem& p, const Vector& pi) {
  const Vector grad = p.ls.gram * pi - p.ls.rhs;
  std::vector<Vector> columns;
  std::vector<std::pair<int, Eigen::MatrixXd>> blocks;  // link, V_i
  for (int i = 0; i < 2; ++i) {
    const auto eig = dynkern::detail::symmetric_eigen<Eigen::Matrix4d>(pseudo(pi.segment(10 * i, 10)));
    const double top = eig.values.cwiseAbs().maxCoeff();
    int k = 0;
    while (k < 4 && eig.values(k) < 1e-5 * top) ++k;
    if (k == 0) continue;
    const Eigen::MatrixXd v = eig.vectors.leftCols(k);
    blocks.push_back({i, v});
    for (int a = 0; a < k; ++a) {
      for (int b = a; b < k; ++b) {
        // The gradient of ⟨Λ, J(π_i)⟩ for Λ = sym(v_a v_bᵀ).
        const Eigen::Matrix4d lam = 0.5 * (v.col(a) * v.col(b).transpose() + v.col(b) * v.col(a).transpose());
        Vector col = Vector::Zero(26);
        for (int e = 0; e < 10; ++e) {
          Vector unit = Vector::Zero(10);
          unit(e) = 1.0;
          col(10 * i + e) = (lam.array() * pseudo(unit).array()).sum();
        }
        columns.push_back(col);
      }
    }
  }
  std::vector<Index> bounds;
  for (Index k : {20, 21, 23, 24}) {
    if (pi(k) < 1e-7) bounds.push_back(k);
  }
  for (Index k : bounds) {
    Vector col = Vector::Zero(26);
    col(k) = 1.0;
    columns.push_back(col);
  }
  if (columns.empty()) return {grad.norm() / p.ls.rhs.norm(), 0.0};
  Matrix a(26, static_cast<Index>(columns.size()));
  for (std::size_t c = 0; c < columns.size(); ++c) a.col(static_cast<Index>(c)) = columns[c];
  const Vector z = a.colPivHouseholderQr().solve(grad);
  double dual_min = std::numeric_limits<double>::infinity();
  Index at = 0;
  for (const auto& [link, v] : blocks) {
    const Index k = v.cols();
    Matrix zi(k, k);
    for (Index r = 0; r < k; ++r) {
      for (Index c = r; c < k; ++c) zi(r, c) = zi(c, r) = (r == c ? 1.0 : 0.5) * z(at++);
    }
    dual_min = std::min(dual_min, dynkern::detail::symmetric_eigen<Matrix>(zi).values(0) / z.norm());
  }
  for (std::size_t b = 0; b < bounds.size(); ++b) dual_min = std::min(dual_min, z(at++) / z.norm());
  return {(a * z - grad).norm() / p.ls.rhs.norm(), dual_min};
}

// Data of an impossible link 2 (negative moment of inertia about its joint):
// no consistent completion exists; the fit is consistent and satisfies the
// KKT conditions of the constrained least squares.
TEST(ParameterFit, ImpossibleLinkGivesTheConstrainedOptimum) {
  Vector pi = dynkern::testing::random_planar_parameters(61);
  pi(19) = -0.5;  // I_zz of link 2: B = I_zz2 + 2a2·h_x2 + a2²·m2 < 0
  const Problem p = make_problem(pi, 300, 0.01, 610, all_columns());
  const ParameterLayout layout = ParameterLayout::standard(2, MeanTerms{});
  dynkern::ParameterFitOptions none;
  none.consistency = dynkern::MeanConsistency::None;
  const ParameterFit plain = dynkern::fit_parameters(p.ls, p.base, layout, none);
  ASSERT_FALSE(plain.link_consistent[1]) << "least squares should find the impossible link";
  const ParameterFit fit = dynkern::fit_parameters(p.ls, p.base, layout);
  ASSERT_EQ(fit.status, dynkern::Status::Successful) << fit.message;
  EXPECT_EQ(fit.outcome, dynkern::ConsistencyOutcome::Constrained);
  expect_consistent(fit);
  const auto [stationarity, dual_min] = kkt_residual(p, fit.parameters);
  EXPECT_LT(stationarity, 1e-5);
  EXPECT_GT(dual_min, -1e-6);
  EXPECT_GT(fit.residual_sum_of_squares, plain.residual_sum_of_squares);
}

// Few, noisy states: least squares completes non-physically, the default fit
// stays consistent.
TEST(ParameterFit, FewNoisyStatesStayConsistent) {
  const Vector pi = dynkern::testing::random_planar_parameters(71);
  const Problem p = make_problem(pi, 12, 1.0, 710, all_columns());
  const ParameterLayout layout = ParameterLayout::standard(2, MeanTerms{});
  dynkern::ParameterFitOptions none;
  none.consistency = dynkern::MeanConsistency::None;
  const ParameterFit plain = dynkern::fit_parameters(p.ls, p.base, layout, none);
  const ParameterFit fit = dynkern::fit_parameters(p.ls, p.base, layout);
  ASSERT_EQ(fit.status, dynkern::Status::Successful) << fit.message;
  expect_consistent(fit);
  bool plain_physical = plain.link_consistent[0] && plain.link_consistent[1];
  for (bool b : plain.nonnegative_satisfied) plain_physical = plain_physical && b;
  if (fit.outcome == dynkern::ConsistencyOutcome::Completion) {
    EXPECT_LT(prediction_gap(p, fit), 1e-12);
  } else {
    const auto [stationarity, dual_min] = kkt_residual(p, fit.parameters);
    EXPECT_LT(stationarity, 1e-5);
    EXPECT_GT(dual_min, -1e-6);
  }
  EXPECT_FALSE(plain_physical) << "the scenario should make least squares non-physical";
}

// Friction only (every parameter a base parameter, d = 0): the completion is
// the least squares itself when it is consistent, and a negative Coulomb
// coefficient is clamped at the optimum of the remaining columns.
TEST(ParameterFit, FrictionOnlyWithoutNullSpace) {
  MeanTerms terms;
  terms.rigid = false;
  const std::vector<Index> cols = terms.columns(2);
  Vector pi = Vector::Zero(26);
  pi.tail(6) << 0.3, 0.2, 0.1, 0.4, -0.3, -0.2;
  const Problem p = make_problem(pi, 200, 0.0, 810, cols);
  const ParameterLayout layout = ParameterLayout::standard(2, terms);
  ASSERT_EQ(p.base.rank(), 6);
  const ParameterFit fit = dynkern::fit_parameters(p.ls, p.base, layout);
  ASSERT_EQ(fit.status, dynkern::Status::Successful) << fit.message;
  EXPECT_EQ(fit.outcome, dynkern::ConsistencyOutcome::Constrained);
  // Joint 2 without its Coulomb column, by a direct least-squares solve.
  const Matrix y2 = p.y(Eigen::seq(1, Eigen::last, 2), std::vector<Index>{3, 5});
  const Vector t2 = p.tau.col(1);
  const Vector ref = y2.colPivHouseholderQr().solve(t2);
  EXPECT_NEAR(fit.parameters(4), 0.0, 1e-9);
  EXPECT_NEAR(fit.parameters(3), ref(0), 1e-6);
  EXPECT_NEAR(fit.parameters(5), ref(1), 1e-6);
  EXPECT_NEAR(fit.parameters(0), 0.3, 1e-9);
  EXPECT_NEAR(fit.parameters(1), 0.2, 1e-9);

  pi(24) = 0.3;
  const Problem good = make_problem(pi, 200, 0.0, 812, cols);
  const ParameterFit exact = dynkern::fit_parameters(good.ls, good.base, layout);
  EXPECT_EQ(exact.outcome, dynkern::ConsistencyOutcome::Completion);
  EXPECT_LT((exact.parameters - pi.tail(6)).norm(), 1e-12);
}

TEST(ParameterFit, RejectsMismatchedInput) {
  const Problem p = make_problem(dynkern::testing::random_planar_parameters(1), 50, 0.0, 90, all_columns());
  const ParameterLayout layout = ParameterLayout::standard(2, MeanTerms{});
  dynkern::ParameterFitOptions o;
  o.nominal = Vector::Zero(5);
  EXPECT_THROW(dynkern::fit_parameters(p.ls, p.base, layout, o), std::invalid_argument);
  o = {};
  o.admm.margin = 0.0;
  EXPECT_THROW(dynkern::fit_parameters(p.ls, p.base, layout, o), std::invalid_argument);
  EXPECT_THROW(dynkern::fit_parameters(p.ls, p.base, ParameterLayout::standard(3, MeanTerms{})), std::invalid_argument);
}

}  // namespace
