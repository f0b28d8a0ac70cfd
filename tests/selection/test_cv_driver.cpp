// The one CV driver, for every solver: each candidate's validation error
// against a brute-force dense refit of every fold written here from the
// solvers' formulas (explicit Gram matrices, the centres or the feature map
// of the whole training set as the CV documents), the chosen candidate of
// each output against the argmin of those errors, the contiguous split on a
// time series, and the errors of the driver's own checks.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "dynkern/core/random.hpp"
#include "dynkern/selection/cv.hpp"
#include "dynkern/selection/folds.hpp"
#include "dynkern/solvers/centres.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

constexpr int kN = 2;
constexpr double kInf = std::numeric_limits<double>::infinity();

// rbfs of SPEC §2 on raw rows: exp(−‖φ(x) − φ(y)‖²/(2σ)), φ = (cos q, sin q, q̇, q̈).
Vector phi(const Matrix& X, Index i) {
  Vector p(4 * kN);
  for (int k = 0; k < kN; ++k) {
    p[k] = std::cos(X(i, k));
    p[kN + k] = std::sin(X(i, k));
  }
  p.segment(2 * kN, 2 * kN) = X.row(i).segment(kN, 2 * kN).transpose();
  return p;
}

Matrix gram(const Matrix& A, const Matrix& B, double sigma) {
  Matrix K(A.rows(), B.rows());
  for (Index i = 0; i < A.rows(); ++i) {
    for (Index j = 0; j < B.rows(); ++j) K(i, j) = std::exp(-(phi(A, i) - phi(B, j)).squaredNorm() / (2 * sigma));
  }
  return K;
}

double wendland_c2(double distance, double radius, int dimension) {  // φ_{d,1}
  const double rho = distance / radius;
  if (rho >= 1) return 0;
  const double l = dimension / 2 + 2;
  return std::pow(1 - rho, l + 1) * ((l + 1) * rho + 1);
}

Matrix rows(const Matrix& M, const std::vector<Index>& idx) { return M(idx, Eigen::all); }

struct Problem {
  Matrix X, Y;
};

Problem problem(Index n, std::uint64_t seed) {
  const Dataset d = testing::random_dataset(n, kN, seed, 1.0, 1.0);
  Problem p{d.X, d.tau};
  // Some noise so that λ matters.
  testing::Lcg g{seed + 1};
  for (Index i = 0; i < p.Y.size(); ++i) p.Y.data()[i] += g.uniform(-0.05, 0.05);
  return p;
}

// Validation MSE per output of one candidate, pooled over the folds, with
// each fold's model fitted densely on the other folds: exact KRR,
// Nyström over `centres` (all samples' indices), ridge on the features Z,
// or sparse + low-rank with K̃ = Q + (K − Q)∘T.
Vector brute_force(SolverKind solver, const Problem& p, const std::vector<int>& folds, const CvCandidate& c,
                   const std::vector<Index>& centres, const Matrix& Z) {
  const Index n = p.X.rows();
  const Matrix K = gram(p.X, p.X, c.kernel.sigma);
  Matrix Kt = K;  // the kernel the solver fits with
  if (solver == SolverKind::Nystrom || solver == SolverKind::SparseLowRank) {
    const Matrix Knm = K(Eigen::all, centres);
    const Matrix Q = Knm * K(centres, centres).ldlt().solve(Knm.transpose());
    Kt = Q;
    if (solver == SolverKind::SparseLowRank) {
      for (Index i = 0; i < n; ++i) {
        for (Index j = 0; j < n; ++j) {
          Kt(i, j) += (K(i, j) - Q(i, j)) * wendland_c2((phi(p.X, i) - phi(p.X, j)).norm(), c.taper_radius, 4 * kN);
        }
      }
    }
  }
  Vector sse = Vector::Zero(p.Y.cols());
  for (int f = 0; f < 3; ++f) {
    const std::vector<Index> tr = fold_indices(folds, f, false), va = fold_indices(folds, f, true);
    Matrix pred;
    if (solver == SolverKind::RandomFeatures) {
      const Matrix Zr = rows(Z, tr);
      const Matrix A = Zr.transpose() * Zr + c.lambda * Matrix::Identity(Z.cols(), Z.cols());
      pred = rows(Z, va) * A.ldlt().solve(Zr.transpose() * rows(p.Y, tr));
    } else if (solver == SolverKind::Nystrom) {
      // α = (K_Rmᵀ K_Rm + λ K_mm)⁻¹ K_Rmᵀ y_R over the centres of all samples.
      const Matrix Krm = K(tr, centres), Kvm = K(va, centres);
      const Matrix A = Krm.transpose() * Krm + c.lambda * K(centres, centres);
      pred = Kvm * A.fullPivLu().solve(Krm.transpose() * rows(p.Y, tr));
    } else {
      const Matrix A = Kt(tr, tr) + c.lambda * Matrix::Identity(static_cast<Index>(tr.size()), static_cast<Index>(tr.size()));
      pred = Kt(va, tr) * A.ldlt().solve(rows(p.Y, tr));
    }
    sse += (pred - rows(p.Y, va)).array().square().colwise().sum().matrix().transpose();
  }
  return sse / static_cast<double>(n);
}

class CvDriver : public ::testing::TestWithParam<SolverKind> {};

TEST_P(CvDriver, CandidateErrorsMatchBruteForceRefitsAndTheChoiceIsTheirArgmin) {
  const SolverKind solver = GetParam();
  const Problem p = problem(150, 7);
  CvOptions cv;
  cv.kernel = KernelType::Rbfs;
  cv.grid.sigma = {1.0, 6.0};
  cv.grid.lambda = {1e-4, 1e-2, 1.0};
  if (solver == SolverKind::SparseLowRank) cv.grid.taper_radius = {0.8, 1.6};
  cv.split = CvSplit::Random;
  cv.seed = 3;
  SolverOptions so;
  so.solver = solver;
  so.nystrom.rank = so.sparse.rank = 30;
  so.nystrom.centres.seed = so.sparse.centres.seed = 5;
  so.features.features = 120;
  so.features.seed = 4;
  const CvResult r = cross_validate(p.X, p.Y, cv, *make_solver(so));
  ASSERT_EQ(r.candidates.size(), 2u * 3u * (solver == SolverKind::SparseLowRank ? 2u : 1u));
  const std::vector<Index> centres = uniform_centres(p.X.rows(), 30, 5);  // the CV's uniform rule
  std::vector<Vector> ref;
  for (const CvCandidate& c : r.candidates) {
    Matrix Z;
    if (solver == SolverKind::RandomFeatures) {
      const Kernel k(c.kernel);
      Z = evaluate_features(make_feature_map(k.fitted_to(k.prepare(p.X)), p.X, so.features), p.X);
    }
    ref.push_back(brute_force(solver, p, r.folds, c, centres, Z));
    EXPECT_LT((c.mse - ref.back()).cwiseAbs().maxCoeff(), 1e-6 * ref.back().maxCoeff())
        << to_string(solver) << " sigma " << c.kernel.sigma << " lambda " << c.lambda << " r " << c.taper_radius;
  }
  for (Index j = 0; j < p.Y.cols(); ++j) {
    double best = kInf;
    for (const Vector& e : ref) best = std::min(best, e[j]);
    // The choice is the argmin (up to ties within the agreement above).
    EXPECT_LE(ref[static_cast<std::size_t>(r.best[static_cast<std::size_t>(j)])][j], best * (1 + 1e-6)) << to_string(solver);
  }
  EXPECT_EQ(r.solver, solver);
}

INSTANTIATE_TEST_SUITE_P(EverySolver, CvDriver,
                         ::testing::Values(SolverKind::Exact, SolverKind::Nystrom, SolverKind::RandomFeatures,
                                           SolverKind::SparseLowRank),
                         [](const auto& param_info) {
                           std::string name = to_string(param_info.param);
                           for (char& ch : name) ch = ch == '-' ? '_' : ch;
                           return name;
                         });

// A trajectory sampled densely (consecutive rows nearly equal) whose targets
// carry noise correlated in time, as real torque logs do (sensor filtering,
// unmodelled effects): random folds validate on rows whose neighbours in
// time — with nearly the same noise — are in the training set, so they
// reward interpolating the noise and pick the smallest λ of the grid, its
// edge; contiguous blocks (what auto chooses here) validate on stretches of
// the motion whose noise the fit has not seen, and pick a larger λ.
TEST(CvSplit, AutoFindsTheTimeSeriesAndAvoidsTheGridEdgeThatRandomFoldsPick) {
  const Index n = 600;
  Matrix X(n, 3 * kN);
  Matrix Y(n, kN);
  testing::Lcg g{11};
  Vector noise = Vector::Zero(kN);
  for (Index i = 0; i < n; ++i) {
    const double t = 0.1 * static_cast<double>(i);
    for (int k = 0; k < kN; ++k) {
      const double w = 1.0 + 0.37 * k;
      X(i, k) = std::sin(w * t + k);
      X(i, kN + k) = w * std::cos(w * t + k);
      X(i, 2 * kN + k) = -w * w * std::sin(w * t + k);
      noise[k] = 0.9 * noise[k] + std::sqrt(1 - 0.81) * std::sqrt(3.0) * g.uniform(-1, 1);  // AR(1), unit variance
    }
    for (int k = 0; k < kN; ++k) Y(i, k) = std::sin(3 * X(i, 0)) * X(i, 2 * kN + k) + X(i, kN + k) + 0.3 * noise[k];
  }
  const SequenceTest t = detect_sequential_rows(X);
  EXPECT_TRUE(t.sequential) << t.ratio;
  // The same rows in a random order are not a time series.
  Rng rng(1);
  EXPECT_FALSE(detect_sequential_rows(X(random_permutation(n, rng), Eigen::all)).sequential);

  CvOptions cv;
  cv.kernel = KernelType::Rbfs;
  cv.grid.sigma = {2.0};
  cv.grid.lambda = {1e-6, 1e-4, 1e-2, 1e-1, 1.0};
  cv.split = CvSplit::Random;
  const CvResult random = cross_validate(X, Y, cv);
  cv.split = CvSplit::Auto;
  const CvResult automatic = cross_validate(X, Y, cv);
  EXPECT_EQ(random.split, CvSplit::Random);
  EXPECT_EQ(automatic.split, CvSplit::Contiguous);
  EXPECT_NE(automatic.split_reason.find("time series"), std::string::npos) << automatic.split_reason;
  EXPECT_EQ(automatic.folds, contiguous_folds(n, 3));
  for (int j = 0; j < kN; ++j) {
    EXPECT_EQ(random.chosen()[static_cast<std::size_t>(j)].lambda, 1e-6) << "joint " << j;
    EXPECT_GT(automatic.chosen()[static_cast<std::size_t>(j)].lambda, 1e-6) << "joint " << j;
  }
}

TEST(CvSplit, ContiguousFoldsAreBlocksInFileOrder) {
  EXPECT_EQ(contiguous_folds(7, 3), (std::vector<int>{0, 0, 1, 1, 2, 2, 2}));  // [0, 2), [2, 4), [4, 7)
  EXPECT_THROW(contiguous_folds(2, 3), std::invalid_argument);
  EXPECT_THROW(parse_cv_split("blocks"), std::invalid_argument);
  EXPECT_EQ(parse_cv_split("contiguous"), CvSplit::Contiguous);
}

TEST(CvDriverChecks, RefusesWhatNoSolverCanUse) {
  const Problem p = problem(40, 9);
  CvOptions cv;
  cv.grid.sigma = {1.0};
  cv.grid.lambda = {1e-2};
  cv.grid.taper_radius = {1.0};  // only sparse + low-rank has a radius axis
  EXPECT_THROW(cross_validate(p.X, p.Y, cv), std::invalid_argument);
  cv.grid.taper_radius.clear();
  Matrix huge = p.Y;
  huge(3, 0) = 1e200;  // its square overflows: named, not "include larger lambda values"
  try {
    cross_validate(p.X, huge, cv);
    ADD_FAILURE() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("squares are finite"), std::string::npos) << e.what();
  }
  // fit_model_cv chooses the joints itself and centres exactly when standardising.
  Dataset d{kN, p.X, p.Y};
  FitOptions fit;
  fit.joints = {JointSpec{}};
  EXPECT_THROW(fit_model_cv(d, cv, fit), std::invalid_argument);
  fit.joints.clear();
  cv.center_targets = true;
  EXPECT_THROW(fit_model_cv(d, cv, fit), std::invalid_argument);
  fit.standardize_targets = true;
  EXPECT_EQ(fit_model_cv(d, cv, fit).status, Status::Successful);
}

}  // namespace
}  // namespace dynkern
