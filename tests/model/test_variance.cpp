// The predictive variance of every solver (SPEC §8, issue 17) against dense
// references written from the Gaussian-process formulas with explicit
// inverses and the naive kernels of SPEC §2 (tests/kernels/reference.hpp):
// exact k(x,x) − k_xᵀ(K + λI)⁻¹k_x; Nyström DTC k(x,x) − Q_xn(Q + λI)⁻¹Q_nx;
// random features in kernel form (zᵀz − z_xᵀZᵀ(ZZᵀ + λI)⁻¹Z z_x, not the
// feature-space form the code uses); sparse + low-rank with the n × n
// approximate kernel Q + (K − Q)∘T built entry by entry. Then the properties:
// non-negative at training points, → 0 there as λ → 0, → s²k(x,x) far from
// the data, the clip and its failure status, the file round trip, and
// bitwise equality at one and two threads.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "dynkern/core/threads.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/model/predictor.hpp"
#include "dynkern/solvers/random_features.hpp"
#include "kernels/reference.hpp"
#include "support/random_data.hpp"
#include "support/temp_dir.hpp"

namespace dynkern {
namespace {

using test::naive_gram;

// One spec per joint (λ of each), store_variance, standardised targets;
// sparse + low-rank with taper radius 2.
FitOptions options(SolverKind solver, KernelType type, double sigma, std::vector<double> lambdas, Index rank = 0) {
  FitOptions o;
  o.solver = solver;
  o.store_variance = true;
  o.standardize_targets = true;
  for (double l : lambdas) {
    JointSpec s;
    s.kernel.type = type;
    s.kernel.sigma = sigma;
    s.kernel.sigma_rbfs = 1.7;
    s.kernel.delta = 0.4;
    s.lambda = l;
    s.taper_radius = solver == SolverKind::SparseLowRank ? 2.0 : 0.0;
    o.joints.push_back(s);
  }
  o.nystrom.rank = rank;
  o.features.features = rank;
  o.sparse.rank = rank;
  return o;
}

// The standardised targets the model was fitted on.
Matrix standardised(const Model& model, const Matrix& tau) {
  Matrix y = tau;
  for (int j = 0; j < model.dof; ++j) y.col(j) = (tau.col(j).array() - model.target.offset[j]) / model.target.scale[j];
  return y;
}

// Reference latent variances (torque units²) from an n × n approximate
// kernel: Kt = K̃(train, train), Kx = K̃(test, train), kxx = K̃(x, x). Per
// joint: s² = yᵀ(K̃ + λI)⁻¹y / n, v = s²·scale²·(kxx − Kx (K̃ + λI)⁻¹ Kxᵀ).
struct Reference {
  Matrix latent;
  Vector noise;  // s²λ·scale² per joint
};
Reference dense_reference(const Model& model, const Matrix& Kt, const Matrix& Kx, const Vector& kxx, const Matrix& y,
                          const std::vector<double>& lambda) {
  const Index n = Kt.rows();
  Reference r{Matrix(Kx.rows(), model.dof), Vector(model.dof)};
  for (int j = 0; j < model.dof; ++j) {
    const Matrix inverse = (Kt + lambda[static_cast<std::size_t>(j)] * Matrix::Identity(n, n)).inverse();
    const double s2 = y.col(j).dot(inverse * y.col(j)) / static_cast<double>(n);
    const double scale2 = model.target.scale[j] * model.target.scale[j];
    r.latent.col(j) = s2 * scale2 * (kxx - (Kx * inverse * Kx.transpose()).diagonal());
    r.noise[j] = s2 * scale2 * lambda[static_cast<std::size_t>(j)];
  }
  return r;
}

// Compares the model's latent and predictive std with the reference:
// |variance − reference| ≤ tol · s²·scale²·kxx.
void expect_matches(const Model& model, const Matrix& X, const Reference& ref, const Vector& kxx, double tol) {
  const PredictionWithStd latent = model.predict_with_std(X, Uncertainty::Latent);
  const PredictionWithStd predictive = model.predict_with_std(X, Uncertainty::Predictive);
  ASSERT_EQ(latent.status, Status::Successful) << latent.message;
  ASSERT_EQ(predictive.status, Status::Successful) << predictive.message;
  EXPECT_TRUE(latent.mean == model.predict(X));
  const Vector s2 = model.signal_variance();
  for (int j = 0; j < model.dof; ++j) {
    EXPECT_NEAR(model.noise_variance()[j], ref.noise[j], 1e-10 * ref.noise[j]);
    for (Index i = 0; i < X.rows(); ++i) {
      const double scale = tol * s2[j] * std::max(kxx[i], 1e-300);
      const double v = latent.std(i, j) * latent.std(i, j);
      EXPECT_NEAR(v, std::max(ref.latent(i, j), 0.0), scale) << "row " << i << " joint " << j;
      EXPECT_NEAR(predictive.std(i, j) * predictive.std(i, j), v + ref.noise[j], scale + 1e-12 * ref.noise[j]);
    }
  }
}

Matrix test_points(const Dataset& train, int N) {
  Matrix X(14, 3 * N);
  X.topRows(11) = testing::random_inputs(11, N, 99);
  X.bottomRows(3) = train.X.topRows(3);  // training points too
  return X;
}

TEST(Variance, ExactMatchesTheExplicitInverse) {
  const Dataset train = testing::random_dataset(50, 2, 1);  // n not a multiple of any tile
  const Matrix X = test_points(train, 2);
  for (KernelType type : {KernelType::Rbfs, KernelType::Pol, KernelType::Mkl}) {
    SCOPED_TRACE(static_cast<int>(type));
    const double sigma = type == KernelType::Rbfs ? 1.5 : 0.8;
    const FitResult r = fit_model(train, options(SolverKind::Exact, type, sigma, {1e-3, 3e-3}));  // two factors
    ASSERT_EQ(r.status, Status::Successful) << r.message;
    ASSERT_TRUE(r.model.has_variance());
    const ExpansionPart& part = std::get<ExpansionPart>(r.model.parts.front());
    EXPECT_EQ(part.variance.factors.lambdas.size(), 2u);
    const KernelParams p = part.kernel.params();
    const Vector kxx = naive_gram(p, X, X).diagonal();
    const Reference ref = dense_reference(r.model, naive_gram(p, train.X, train.X), naive_gram(p, X, train.X), kxx,
                                          standardised(r.model, train.tau), {1e-3, 3e-3});
    expect_matches(r.model, X, ref, kxx, 1e-10);
  }
}

TEST(Variance, NystromIsTheDtcPosteriorOfItsApproximateKernel) {
  const Dataset train = testing::random_dataset(80, 2, 2);
  const Matrix X = test_points(train, 2);
  const FitResult r = fit_model(train, options(SolverKind::Nystrom, KernelType::Rbf, 3.0, {1e-2, 1e-2}, 20));
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  ASSERT_TRUE(r.model.has_variance());
  const ExpansionPart& part = std::get<ExpansionPart>(r.model.parts.front());
  const KernelParams p = part.kernel.params();
  const double eps = r.parts.front().jitter();
  const Matrix& C = part.centres;
  const Matrix kcc_inv = (naive_gram(p, C, C) + eps * Matrix::Identity(C.rows(), C.rows())).inverse();
  const Matrix Knc = naive_gram(p, train.X, C);
  const Matrix Kxc = naive_gram(p, X, C);
  // DTC: the training covariance Q, the test prior exact: k(x,x).
  const Vector kxx = naive_gram(p, X, X).diagonal();
  const Reference ref = dense_reference(r.model, Knc * kcc_inv * Knc.transpose(), Kxc * kcc_inv * Knc.transpose(), kxx,
                                        standardised(r.model, train.tau), {1e-2, 1e-2});
  expect_matches(r.model, X, ref, kxx, 1e-9);
}

TEST(Variance, RandomFeaturesAreTheGaussianProcessOfTheirFeatureKernel) {
  const Dataset train = testing::random_dataset(80, 2, 3);
  const Matrix X = test_points(train, 2);
  for (KernelType type : {KernelType::Rbfs, KernelType::Pol}) {
    SCOPED_TRACE(static_cast<int>(type));
    const FitResult r = fit_model(train, options(SolverKind::RandomFeatures, type, type == KernelType::Pol ? 0.8 : 1.5,
                                                 {1e-2, 5e-2}, 40));
    ASSERT_EQ(r.status, Status::Successful) << r.message;
    ASSERT_TRUE(r.model.has_variance());
    const FeatureMap& map = std::get<FeaturePart>(r.model.parts.front()).map;
    const Matrix Z = evaluate_features(map, train.X);
    const Matrix Zx = evaluate_features(map, X);
    const Vector kxx = Zx.rowwise().squaredNorm();
    const Reference ref = dense_reference(r.model, Z * Z.transpose(), Zx * Z.transpose(), kxx,
                                          standardised(r.model, train.tau), {1e-2, 5e-2});
    expect_matches(r.model, X, ref, kxx, 1e-9);
  }
}

TEST(Variance, SparseLowRankIsTheExactPosteriorUnderQPlusS) {
  const Dataset train = testing::random_dataset(80, 2, 4);
  const Matrix X = test_points(train, 2);
  FitOptions o = options(SolverKind::SparseLowRank, KernelType::Rbfs, 1.5, {1e-2, 4e-2}, 10);
  for (JointSpec& s : o.joints) s.taper_radius = 2.2;
  const FitResult r = fit_model(train, o);
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  ASSERT_TRUE(r.model.has_variance());
  const SparseLowRankPart& part = std::get<SparseLowRankPart>(r.model.parts.front());
  EXPECT_GT(r.parts.front().describe().size(), 0u);
  const KernelParams p = part.kernel.params();
  const double eps = r.parts.front().jitter();
  const Matrix& C = part.centres;
  const Matrix kcc_inv = (naive_gram(p, C, C) + eps * Matrix::Identity(C.rows(), C.rows())).inverse();
  const PointSet ft = part.kernel.prepare(train.X);
  const PointSet fx = part.kernel.prepare(X);
  // K̃ = Q + (K − Q)∘T over (rows, train), T from the distances in the input map.
  auto approximate = [&](const Matrix& A, const PointSet& fa) {
    const Matrix Q = naive_gram(p, A, C) * kcc_inv * naive_gram(p, C, train.X);
    const Matrix K = naive_gram(p, A, train.X);
    Matrix out = Q;
    for (Index i = 0; i < A.rows(); ++i) {
      for (Index j = 0; j < train.size(); ++j) {
        const double d2 = (fa.features.row(i) - ft.features.row(j)).squaredNorm();
        out(i, j) += part.taper.of_squared_distance(d2) * (K(i, j) - Q(i, j));
      }
    }
    return out;
  };
  const Matrix Kt = approximate(train.X, ft);
  Index pairs = 0;  // the sparse part is not just its diagonal
  for (Index i = 0; i < train.size(); ++i) {
    for (Index j = 0; j < i; ++j) pairs += part.taper.of_squared_distance((ft.features.row(i) - ft.features.row(j)).squaredNorm()) > 0.0;
  }
  const Vector kxx = naive_gram(p, X, X).diagonal();  // Q(x,x) + (k − Q)(x,x)·T(0) = k(x,x)
  const Reference ref = dense_reference(r.model, 0.5 * (Kt + Kt.transpose()), approximate(X, fx), kxx,
                                        standardised(r.model, train.tau), {1e-2, 4e-2});
  EXPECT_GT(pairs, 0);
  expect_matches(r.model, X, ref, kxx, 1e-9);
}

// At the training points the latent variance is s²(λ − λ²[(K + λI)⁻¹]_jj) ∈ [0, s²λ]:
// never negative, and → 0 with λ.
TEST(Variance, AtTrainingPointsItVanishesWithLambdaAndIsNeverNegative) {
  const Dataset train = testing::random_dataset(40, 2, 5);
  double previous = std::numeric_limits<double>::infinity();
  for (double lambda : {1e-4, 1e-6, 1e-8}) {
    const FitResult r = fit_model(train, options(SolverKind::Exact, KernelType::Rbfs, 1.5, {lambda, lambda}));
    ASSERT_EQ(r.status, Status::Successful) << r.message;
    const PredictionWithStd p = r.model.predict_with_std(train.X, Uncertainty::Latent);
    ASSERT_EQ(p.status, Status::Successful) << p.message;
    const Vector s2 = r.model.signal_variance();
    double largest = 0.0;
    for (int j = 0; j < 2; ++j) {
      for (Index i = 0; i < train.size(); ++i) {
        const double v = p.std(i, j) * p.std(i, j);
        EXPECT_GE(p.std(i, j), 0.0);
        EXPECT_LE(v, s2[j] * lambda * (1 + 1e-6) + 1e-12 * s2[j]) << "lambda " << lambda;
        largest = std::max(largest, v / s2[j]);
      }
    }
    EXPECT_LT(largest, previous);
    previous = largest;
  }
  // Every solver at its training points with a tiny λ: no negative variance.
  for (SolverKind solver : {SolverKind::Nystrom, SolverKind::RandomFeatures, SolverKind::SparseLowRank}) {
    FitOptions o = options(solver, KernelType::Rbfs, 1.5, {1e-8, 1e-8}, 30);
    const FitResult r = fit_model(train, o);
    ASSERT_EQ(r.status, Status::Successful) << r.message;
    const PredictionWithStd p = r.model.predict_with_std(train.X, Uncertainty::Latent);
    EXPECT_EQ(p.status, Status::Successful) << to_string(solver) << ": " << p.message;
    EXPECT_TRUE((p.std.array() >= 0.0).all()) << to_string(solver);
  }
}

// Far from the data the kernel row vanishes (rbf): the latent variance is the
// prior s²·k(x,x) = s² for exact, Nyström (DTC) and sparse + low-rank; the
// random-feature posterior is at most the prior s²·‖z(x)‖² (its feature kernel
// does not vanish far away: docs/uncertainty.md).
TEST(Variance, FarFromTheDataItIsThePrior) {
  const Dataset train = testing::random_dataset(60, 2, 6);
  Matrix far = Matrix::Constant(2, 6, 60.0);
  far(1, 0) = -80.0;
  for (SolverKind solver : {SolverKind::Exact, SolverKind::Nystrom, SolverKind::SparseLowRank, SolverKind::RandomFeatures}) {
    SCOPED_TRACE(to_string(solver));
    FitOptions o = options(solver, KernelType::Rbf, 2.0, {1e-3, 1e-3}, 20);
    const FitResult r = fit_model(train, o);
    ASSERT_EQ(r.status, Status::Successful) << r.message;
    const PredictionWithStd p = r.model.predict_with_std(far, Uncertainty::Latent);
    ASSERT_EQ(p.status, Status::Successful) << p.message;
    const Vector s2 = r.model.signal_variance();
    for (int j = 0; j < 2; ++j) {
      for (Index i = 0; i < 2; ++i) {
        const double v = p.std(i, j) * p.std(i, j);
        if (solver == SolverKind::RandomFeatures) {
          EXPECT_LE(v, s2[j] * (1 + 1e-12));  // ‖z(x)‖² = 1 for rbf's cos/sin pairs
        } else {
          EXPECT_NEAR(v, s2[j], 1e-12 * s2[j]);
        }
      }
    }
  }
}

TEST(Variance, BelowTheClipIsANumericalFailure) {
  const Dataset train = testing::random_dataset(40, 2, 7);
  FitResult r = fit_model(train, options(SolverKind::Exact, KernelType::Rbfs, 1.5, {1e-3, 1e-3}));
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  ExpansionPart& part = std::get<ExpansionPart>(r.model.parts.front());
  // A factor half its size quadruples ‖F⁻¹k‖²: at training points k(x,x) − 4·(k − s) < 0, far beyond rounding.
  part.variance.factors.factors.front() *= 0.5;
  r.model.finalize();
  const PredictionWithStd p = r.model.predict_with_std(train.X.topRows(5), Uncertainty::Latent);
  EXPECT_EQ(p.status, Status::NumericalIssue);
  EXPECT_NE(p.message.find("row 1, joint 1"), std::string::npos) << p.message;
  EXPECT_TRUE(std::isnan(p.std(0, 0)));
  EXPECT_TRUE(p.mean.allFinite());
}

// rbf on general inputs (SPEC §9: d = 4 columns, k = 2 outputs): the exact
// variance against the explicit inverse with exp(−‖x − y‖²/(2σ)) written
// here, and every solver's Predictor (mean and std) against its batch path.
TEST(Variance, GeneralInputsRbf) {
  const Index n = 45;
  const int d = 4;
  Dataset train;
  train.X = Matrix::Random(n, d);  // Eigen's fixed-seed generator
  train.tau.resize(n, 2);
  train.tau.col(0) = (2.0 * train.X.col(0)).array().sin() + train.X.col(1).array() * train.X.col(2).array();
  train.tau.col(1) = train.X.rowwise().squaredNorm();
  Matrix X(8, d);
  X.topRows(5) = 1.5 * Matrix::Random(5, d);
  X.bottomRows(3) = train.X.topRows(3);
  const double sigma = 0.9;
  auto gram = [&](const Matrix& A, const Matrix& B) {
    Matrix K(A.rows(), B.rows());
    for (Index i = 0; i < A.rows(); ++i) {
      for (Index j = 0; j < B.rows(); ++j) K(i, j) = std::exp(-(A.row(i) - B.row(j)).squaredNorm() / (2.0 * sigma));
    }
    return K;
  };
  for (SolverKind solver : {SolverKind::Exact, SolverKind::Nystrom, SolverKind::RandomFeatures, SolverKind::SparseLowRank}) {
    SCOPED_TRACE(to_string(solver));
    const FitResult r = fit_model(train, options(solver, KernelType::Rbf, sigma, {1e-3, 4e-3}, 20));
    ASSERT_EQ(r.status, Status::Successful) << r.message;
    ASSERT_TRUE(r.model.has_variance());
    EXPECT_EQ(r.model.inputs, d);
    if (solver == SolverKind::Exact) {
      const Vector kxx = Vector::Ones(X.rows());
      const Reference ref = dense_reference(r.model, gram(train.X, train.X), gram(X, train.X), kxx,
                                            standardised(r.model, train.tau), {1e-3, 4e-3});
      expect_matches(r.model, X, ref, kxx, 1e-10);
    }
    const PredictionWithStd batch = r.model.predict_with_std(X);
    ASSERT_EQ(batch.status, Status::Successful) << batch.message;
    Predictor predictor(r.model, true);
    std::vector<double> tau(2), sd(2);
    for (Index i = 0; i < X.rows(); ++i) {
      const Vector x = X.row(i).transpose();
      ASSERT_EQ(predictor.predict(x.data(), tau.data(), sd.data()), Status::Successful);
      for (int j = 0; j < 2; ++j) {
        EXPECT_NEAR(tau[static_cast<std::size_t>(j)], batch.mean(i, j), 1e-10 * (1.0 + std::abs(batch.mean(i, j))));
        EXPECT_NEAR(sd[static_cast<std::size_t>(j)], batch.std(i, j), 1e-10 * batch.std(i, j));
      }
    }
  }
}

TEST(Variance, FileRoundTripAndModelsWithoutVariance) {
  testing::TempDir dir;
  const Dataset train = testing::random_dataset(60, 2, 8);
  const Matrix X = test_points(train, 2);
  for (SolverKind solver : {SolverKind::Exact, SolverKind::Nystrom, SolverKind::RandomFeatures, SolverKind::SparseLowRank}) {
    SCOPED_TRACE(to_string(solver));
    FitOptions o = options(solver, KernelType::Rbfs, 1.5, {1e-3, 2e-3}, 16);
    const FitResult r = fit_model(train, o);
    ASSERT_EQ(r.status, Status::Successful) << r.message;
    save_model(dir.file("m.dkm"), r.model);
    const Model back = load_model(dir.file("m.dkm"));
    ASSERT_TRUE(back.has_variance());
    const PredictionWithStd a = r.model.predict_with_std(X);
    const PredictionWithStd b = back.predict_with_std(X);
    EXPECT_TRUE(a.std == b.std);
    EXPECT_TRUE(r.model.noise_variance() == back.noise_variance());
    // Without store_variance: s² is kept, the factors are not.
    o.store_variance = false;
    const FitResult plain = fit_model(train, o);
    ASSERT_EQ(plain.status, Status::Successful) << plain.message;
    save_model(dir.file("plain.dkm"), plain.model);
    const Model loaded = load_model(dir.file("plain.dkm"));
    EXPECT_FALSE(loaded.has_variance());
    EXPECT_TRUE(loaded.noise_variance() == r.model.noise_variance());
    EXPECT_THROW(loaded.predict_with_std(X), InvalidArgument);
    EXPECT_TRUE(loaded.predict(X) == plain.model.predict(X));
  }
  // A format-1 model has no variance record at all.
  const Model old = load_model(std::string(DYNKERN_FIXTURE_DIR) + "/model-v1/exact-rbfs.dkm");
  EXPECT_FALSE(old.has_variance());
  EXPECT_TRUE(old.signal_variance().array().isNaN().all());
}

TEST(Variance, SameBitsAtOneAndTwoThreads) {
  const Dataset train = testing::random_dataset(300, 2, 9);
  const Matrix X = testing::random_inputs(300, 2, 10);
  for (SolverKind solver : {SolverKind::Exact, SolverKind::Nystrom, SolverKind::RandomFeatures, SolverKind::SparseLowRank}) {
    SCOPED_TRACE(to_string(solver));
    FitOptions o = options(solver, KernelType::Mkl, 0.8, {1e-3, 2e-3}, 40);
    set_num_threads(1);
    const FitResult one = fit_model(train, o);
    ASSERT_EQ(one.status, Status::Successful) << one.message;
    const Matrix s1 = one.model.predict_with_std(X).std;
    set_num_threads(2);
    const FitResult two = fit_model(train, o);
    const Matrix s2 = two.model.predict_with_std(X).std;
    EXPECT_TRUE(s1 == s2);
  }
  set_num_threads(0);
}

}  // namespace
}  // namespace dynkern
