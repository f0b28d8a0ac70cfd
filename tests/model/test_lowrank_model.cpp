// Models fitted with the Nyström and random-feature solvers: predictions
// against the solvers' own formulas evaluated independently, and the model
// file round trip for every part kind.
#include <gtest/gtest.h>

#include <cmath>

#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "support/random_data.hpp"
#include "support/temp_dir.hpp"

namespace dynkern {
namespace {

Dataset make_data(Index n, int N, unsigned long long seed) { return testing::random_dataset(n, N, seed); }

FitOptions options_for(SolverKind solver, KernelType type, Index rank) {
  FitOptions o;
  JointSpec spec;
  spec.kernel.type = type;
  spec.kernel.sigma = type == KernelType::Pol ? 1.0 : 3.0;
  spec.kernel.sigma_rbfs = 3.0;
  spec.kernel.delta = 0.4;
  spec.lambda = 1e-3;
  o.joints = {spec};
  o.solver = solver;
  o.nystrom.rank = rank;
  o.features.features = rank;
  return o;
}

TEST(LowrankModel, NystromModelPredictsItsExpansion) {
  const Dataset train = make_data(700, 3, 1);
  const Dataset test = make_data(50, 3, 2);
  FitOptions o = options_for(SolverKind::Nystrom, KernelType::Rbfs, 120);
  o.nystrom.centres.method = CentreSelection::Pivoted;
  o.standardize_targets = true;
  const FitResult r = fit_model(train, o);
  ASSERT_EQ(r.status, Status::Successful) << r.message;
  EXPECT_EQ(r.model.solver, "nystrom");
  ASSERT_EQ(r.model.parts.size(), 1u);
  EXPECT_EQ(r.model.centre_count(), 120);
  EXPECT_EQ(r.rank(), 120);
  // The expansion evaluated term by term from the SPEC formula.
  const ExpansionPart& part = std::get<ExpansionPart>(r.model.parts[0]);
  const Matrix pred = r.model.predict(test.X);
  for (Index i = 0; i < test.size(); i += 7) {
    for (int j = 0; j < 3; ++j) {
      double f = 0;
      for (Index c = 0; c < part.centres.rows(); ++c) {
        double d2 = 0;
        for (int k = 0; k < 3; ++k) {
          d2 += std::pow(std::cos(test.X(i, k)) - std::cos(part.centres(c, k)), 2) +
                std::pow(std::sin(test.X(i, k)) - std::sin(part.centres(c, k)), 2);
        }
        for (int k = 3; k < 9; ++k) d2 += std::pow(test.X(i, k) - part.centres(c, k), 2);
        f += part.alpha(c, j) * std::exp(-d2 / 6.0);
      }
      f = r.model.target.offset[j] + r.model.target.scale[j] * f;
      EXPECT_NEAR(pred(i, j), f, 1e-10 * (1 + std::abs(f)));
    }
  }
  // The centres are training inputs.
  for (Index c = 0; c < part.centres.rows(); ++c) {
    bool found = false;
    for (Index i = 0; i < train.size() && !found; ++i) found = part.centres.row(c) == train.X.row(i);
    EXPECT_TRUE(found);
  }
}

TEST(LowrankModel, RandomFeatureModelPredictsZW) {
  const Dataset train = make_data(600, 2, 3);
  const Dataset test = make_data(40, 2, 4);
  for (KernelType type : {KernelType::Rbf, KernelType::Rbfs, KernelType::Pol, KernelType::Mkl}) {
    const FitOptions o = options_for(SolverKind::RandomFeatures, type, 200);
    const FitResult r = fit_model(train, o);
    ASSERT_EQ(r.status, Status::Successful) << r.message;
    EXPECT_EQ(r.model.solver, "rff");
    ASSERT_EQ(r.model.parts.size(), 1u);
    ASSERT_EQ(r.model.parts_of<FeaturePart>().size(), 1u);
    const FeaturePart& part = std::get<FeaturePart>(r.model.parts[0]);
    const Matrix ref = evaluate_features(part.map, test.X) * part.weights;
    EXPECT_LT((r.model.predict(test.X) - ref).norm(), 1e-13 * ref.norm()) << to_string(type);
  }
}

TEST(LowrankModel, FileRoundTripKeepsPredictionsBitwise) {
  const Dataset train = make_data(400, 2, 5);
  const Dataset test = make_data(30, 2, 6);
  testing::TempDir dir;
  for (SolverKind solver : {SolverKind::Nystrom, SolverKind::RandomFeatures}) {
    for (KernelType type : {KernelType::Rbfs, KernelType::Pol, KernelType::Mkl}) {
      FitOptions o = options_for(solver, type, 60);
      o.features.pol = PolFeatures::Random;  // exercise every feature block
      o.scale_inputs = true;
      const FitResult r = fit_model(train, o);
      ASSERT_EQ(r.status, Status::Successful) << r.message;
      const std::string path = dir.file("m.dkm");
      save_model(path, r.model);
      const Model back = load_model(path);
      EXPECT_EQ(back.solver, r.model.solver);
      EXPECT_EQ(back.feature_count(), r.model.feature_count());
      const Matrix a = r.model.predict(test.X), b = back.predict(test.X);
      EXPECT_EQ(a, b) << to_string(solver) << " " << to_string(type);
    }
  }
}

TEST(LowrankModel, InvalidFeaturePartsAreRejected) {
  const Dataset train = make_data(100, 2, 7);
  const FitResult r = fit_model(train, options_for(SolverKind::RandomFeatures, KernelType::Rbf, 20));
  ASSERT_EQ(r.status, Status::Successful);
  Model m = r.model;
  auto features = [](Model& model) -> FeaturePart& { return std::get<FeaturePart>(model.parts[0]); };
  features(m).weights.conservativeResize(19, 2);
  EXPECT_THROW(m.finalize(), std::invalid_argument);
  m = r.model;
  features(m).joints = {0};
  features(m).lambda = {1e-3};
  features(m).weights.conservativeResize(20, 1);
  EXPECT_THROW(m.finalize(), std::invalid_argument);  // joint 2 not covered
  m = r.model;
  features(m).map.gaussian_frequencies(0, 0) = std::nan("");
  EXPECT_THROW(m.finalize(), std::invalid_argument);
  EXPECT_THROW(parse_solver_kind("svd"), std::invalid_argument);
  EXPECT_EQ(parse_solver_kind("rff"), SolverKind::RandomFeatures);
}

}  // namespace
}  // namespace dynkern
