// Models fitted with the sparse + low-rank solver: predictions against the
// solver's formula evaluated term by term here (naive rbfs kernel, Wendland
// taper by its closed form, a scan over all training points), the model file
// round trip, invalid parts, and the cross-validated fit's choice.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/selection/cv.hpp"
#include "support/random_data.hpp"
#include "support/temp_dir.hpp"

namespace dynkern {
namespace {

Dataset make_unit_data(Index n, int N, unsigned long long seed) { return testing::random_dataset(n, N, seed, 1.0, 1.0); }

FitOptions sparse_options(double sigma, double radius, Index rank) {
  FitOptions o;
  JointSpec spec;
  spec.kernel.type = KernelType::Rbfs;
  spec.kernel.sigma = sigma;
  spec.lambda = 1e-2;
  spec.taper_radius = radius;
  o.joints = {spec};
  o.solver = SolverKind::SparseLowRank;
  o.sparse.rank = rank;
  return o;
}

// [cos q, sin q, q̇, q̈] of one raw row (SPEC §2, the rbfs input map).
Vector phi(const Matrix& X, Index i, int N) {
  Vector p(4 * N);
  for (int k = 0; k < N; ++k) {
    p[k] = std::cos(X(i, k));
    p[N + k] = std::sin(X(i, k));
  }
  p.segment(2 * N, 2 * N) = X.row(i).segment(N, 2 * N).transpose();
  return p;
}

TEST(SparseLowRankModel, PredictsTheNystromPartPlusTheTaperedResidualTermByTerm) {
  const int N = 2;
  const Dataset train = make_unit_data(500, N, 1);
  const Dataset test = make_unit_data(37, N, 2);
  const double sigma = 2.0, radius = 1.1;
  FitOptions o = sparse_options(sigma, radius, 40);
  o.standardize_targets = true;
  const FitResult r = fit_model(train, o);
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  EXPECT_EQ(r.model.solver, "sparse-lowrank");
  ASSERT_EQ(r.model.parts_of<SparseLowRankPart>().size(), 1u);
  ASSERT_EQ(r.parts.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<SparseLowRankSummary>(r.parts[0].details));
  EXPECT_EQ(r.rank(), 40);
  EXPECT_EQ(r.model.sparse_sample_count(), 500);
  const SparseLowRankPart& part = std::get<SparseLowRankPart>(r.model.parts[0]);
  EXPECT_EQ(part.taper.dimension, 4 * N);
  EXPECT_EQ(part.taper.radius, radius);
  auto k = [&](const Vector& a, const Vector& b) { return std::exp(-(a - b).squaredNorm() / (2 * sigma)); };
  const Index m = part.centres.rows();
  Matrix C(m, 4 * N), P(train.size(), 4 * N);
  for (Index c = 0; c < m; ++c) C.row(c) = phi(part.centres, c, N).transpose();
  for (Index j = 0; j < train.size(); ++j) P.row(j) = phi(train.X, j, N).transpose();
  Matrix Kmm(m, m), Kmn(m, train.size());
  for (Index a = 0; a < m; ++a) {
    for (Index b = 0; b < m; ++b) Kmm(a, b) = k(C.row(a).transpose(), C.row(b).transpose());
    for (Index j = 0; j < train.size(); ++j) Kmn(a, j) = k(C.row(a).transpose(), P.row(j).transpose());
  }
  const Matrix G = Kmm.ldlt().solve(Kmn);  // g_j
  const Matrix pred = r.model.predict(test.X);
  const double l = 4 * N / 2 + 1 + 1;  // Wendland φ_{8,1}: ℓ = ⌊d/2⌋ + 2
  Index residual_terms = 0;
  for (Index i = 0; i < test.size(); ++i) {
    const Vector x = phi(test.X, i, N);
    Vector km(m);
    for (Index c = 0; c < m; ++c) km[c] = k(x, C.row(c).transpose());
    for (int j = 0; j < N; ++j) {
      double f = km.dot(G * part.alpha.col(j));
      for (Index t = 0; t < train.size(); ++t) {
        const double rho = (x - P.row(t).transpose()).norm() / radius;
        if (rho >= 1) continue;
        residual_terms += j == 0 ? 1 : 0;
        const double taper = std::pow(1 - rho, l + 1) * ((l + 1) * rho + 1);
        f += taper * (k(x, P.row(t).transpose()) - km.dot(G.col(t))) * part.alpha(t, j);
      }
      f = r.model.target.offset[j] + r.model.target.scale[j] * f;
      EXPECT_NEAR(pred(i, j), f, 1e-9 * (1 + std::abs(f))) << i << " " << j;
    }
  }
  EXPECT_GT(residual_terms, test.size());  // the residual part is exercised
}

TEST(SparseLowRankModel, FileRoundTripKeepsPredictionsBitwiseWithPerJointRadii) {
  const int N = 3;
  const Dataset train = make_unit_data(350, N, 3);
  const Dataset test = make_unit_data(60, N, 4);
  testing::TempDir dir;
  FitOptions o = sparse_options(3.0, 1.0, 30);
  o.scale_inputs = true;
  o.joints.resize(3, o.joints[0]);
  o.joints[1].taper_radius = 1.5;  // its own part
  o.joints[2].lambda = 1e-1;       // same part as joint 1 (same kernel and radius)
  const FitResult r = fit_model(train, o);
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  ASSERT_EQ(r.model.parts_of<SparseLowRankPart>().size(), 2u);
  EXPECT_EQ(part_joints(r.model.parts[0]), (std::vector<int>{0, 2}));
  EXPECT_EQ(part_joints(r.model.parts[1]), (std::vector<int>{1}));
  const std::string path = dir.file("m.dkm");
  save_model(path, r.model);
  const Model back = load_model(path);
  EXPECT_EQ(back.solver, "sparse-lowrank");
  ASSERT_EQ(back.parts_of<SparseLowRankPart>().size(), 2u);
  EXPECT_EQ(back.parts_of<SparseLowRankPart>()[1]->taper.radius, 1.5);
  EXPECT_EQ(back.parts_of<SparseLowRankPart>()[0]->lambda, (std::vector<double>{1e-2, 1e-1}));
  EXPECT_EQ(r.model.predict(test.X), back.predict(test.X));
  // Single-point (equal up to the summation order of the batched products) and NaN queries.
  const Matrix one = back.predict(test.X.topRows(1)), all = r.model.predict(test.X);
  EXPECT_LT((one - all.topRows(1)).norm(), 1e-12 * all.topRows(1).norm());
  Matrix bad = test.X.topRows(2);
  bad(1, 0) = std::nan("");
  EXPECT_THROW(back.predict(bad), std::invalid_argument);
}

TEST(SparseLowRankModel, InvalidSparsePartsAreRejected) {
  const Dataset train = make_unit_data(120, 2, 5);
  const FitResult r = fit_model(train, sparse_options(2.0, 1.0, 15));
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  Model m = r.model;
  auto sparse = [](Model& model) -> SparseLowRankPart& { return std::get<SparseLowRankPart>(model.parts[0]); };
  sparse(m).alpha.conservativeResize(119, 2);
  EXPECT_THROW(m.finalize(), std::invalid_argument);
  m = r.model;
  sparse(m).taper.dimension = 6;  // rbfs with N = 2 has 8 features
  EXPECT_THROW(m.finalize(), std::invalid_argument);
  m = r.model;
  sparse(m).taper.radius = -1.0;
  EXPECT_THROW(m.finalize(), std::invalid_argument);
  m = r.model;
  sparse(m).residual_basis(3, 4) = std::nan("");
  EXPECT_THROW(m.finalize(), std::invalid_argument);
  m = r.model;
  sparse(m).joints = {0};
  sparse(m).lambda = {1e-2};
  sparse(m).alpha.conservativeResize(120, 1);
  sparse(m).centre_weights.conservativeResize(15, 1);
  EXPECT_THROW(m.finalize(), std::invalid_argument);  // joint 2 not covered
  FitOptions o = sparse_options(2.0, 0.0, 15);
  EXPECT_THROW(fit_model(train, o), std::invalid_argument);  // no radius
}

TEST(SparseLowRankModel, CrossValidatedFitRefitsEachJointsArgmin) {
  const int N = 2;
  const Dataset train = make_unit_data(400, N, 6);
  CvOptions cv;
  cv.kernel = KernelType::Rbfs;
  cv.grid.sigma = {1.0, 4.0};
  cv.grid.lambda = {1e-3, 1e-1};
  cv.grid.taper_radius = {0.7, 1.4};
  cv.folds = 3;
  FitOptions fit = sparse_options(1.0, 1.0, 30);
  fit.joints.clear();
  CvResult res;
  const FitResult r = fit_model_cv(train, cv, fit, &res);
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  ASSERT_EQ(res.candidates.size(), 2u * 2u * 2u);
  ASSERT_EQ(res.best.size(), 2u);
  EXPECT_EQ(res.stats.factorizations, 2 * 2 * 3 * 2);  // σ × r × folds × λ
  for (int j = 0; j < N; ++j) {
    const CvCandidate& best = res.candidates[static_cast<std::size_t>(res.best[static_cast<std::size_t>(j)])];
    for (const CvCandidate& c : res.candidates) EXPECT_LE(best.mse[j], c.mse[j]);
    // The refit uses the choice: the part predicting joint j has its σ, λ and radius.
    bool found = false;
    for (const SparseLowRankPart* p : r.model.parts_of<SparseLowRankPart>()) {
      for (std::size_t c = 0; c < p->joints.size(); ++c) {
        if (p->joints[c] != j) continue;
        found = true;
        EXPECT_EQ(p->kernel.params().sigma, best.kernel.sigma);
        EXPECT_EQ(p->lambda[c], best.lambda);
        EXPECT_EQ(p->taper.radius, best.taper_radius);
      }
    }
    EXPECT_TRUE(found);
  }
  EXPECT_NE(r.model.info_json.find("sparse-lowrank"), std::string::npos);
  // The CV error of the chosen candidate agrees with a held-out check in kind: finite and below the variance.
  for (int j = 0; j < N; ++j) {
    const double var = (train.tau.col(j).array() - train.tau.col(j).mean()).square().mean();
    EXPECT_LT(res.candidates[static_cast<std::size_t>(res.best[static_cast<std::size_t>(j)])].mse[j], var);
  }
}

}  // namespace
}  // namespace dynkern
