// `dynkern fit` and `predict` on general data (SPEC §9: an x1..xd,y1..yk CSV,
// the rbf kernel): every solver against a naive-loop kernel ridge regression
// or the library call with the same options, and the layout errors.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <sstream>

#include "dynkern/io/csv.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "support/cli.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

using testing::CliResult;
using testing::expect_failure;
using testing::run_cli;
using testing::TempDir;

// n rows of d inputs in [-1, 1] (a fixed LCG) and k smooth outputs.
Dataset general_dataset(Index n, int d, int k, unsigned long long seed) {
  testing::Lcg g{seed};
  Dataset data;
  data.X.resize(n, d);
  for (Index i = 0; i < data.X.size(); ++i) data.X.data()[i] = g.uniform(-1.0, 1.0);
  data.tau.resize(n, k);
  for (Index i = 0; i < n; ++i) {
    for (int j = 0; j < k; ++j) data.tau(i, j) = std::sin(2.0 * data.X(i, j % d) + j) + 0.5 * data.X.row(i).squaredNorm();
  }
  return data;
}

// Kernel ridge regression by its definition (SPEC §2-3): α = (K + λI)⁻¹ Y with
// K_ij = exp(−‖x_i − x_j‖² / (2σ)) built by loops, solved by Eigen's LLT.
Matrix naive_krr(const Dataset& train, const Matrix& Xt, double sigma, double lambda) {
  const Index n = train.X.rows();
  Matrix K(n, n);
  for (Index i = 0; i < n; ++i) {
    for (Index j = 0; j < n; ++j) K(i, j) = testing::naive_rbf(train.X.row(i), train.X.row(j), sigma);
  }
  K.diagonal().array() += lambda;
  const Matrix alpha = K.llt().solve(train.tau);
  Matrix Kt(Xt.rows(), n);
  for (Index i = 0; i < Xt.rows(); ++i) {
    for (Index j = 0; j < n; ++j) Kt(i, j) = testing::naive_rbf(Xt.row(i), train.X.row(j), sigma);
  }
  return Kt * alpha;
}

// A CSV of predictions: its header and values.
std::pair<std::string, Matrix> read_predictions(const std::string& path) {
  std::istringstream in(testing::read_text(path));
  std::string header;
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<double> row;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  Matrix m(static_cast<Index>(rows.size()), rows.empty() ? 0 : static_cast<Index>(rows.front().size()));
  for (Index i = 0; i < m.rows(); ++i) {
    for (Index j = 0; j < m.cols(); ++j) m(i, j) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  }
  return {header, m};
}

class GeneralCli : public ::testing::Test {
 protected:
  void SetUp() override {
    write_dataset_csv(dir.file("train.csv"), train);
    Dataset inputs = test;
    inputs.tau.resize(0, 0);
    write_dataset_csv(dir.file("inputs.csv"), inputs);
    write_dataset_csv(dir.file("test.csv"), test);
  }
  TempDir dir;
  const Dataset train = general_dataset(131, 5, 2, 11);  // n not a multiple of the tile (32 below)
  const Dataset test = general_dataset(23, 5, 2, 12);
};

TEST_F(GeneralCli, EverySolverFitsAndPredicts) {
  const double sigma = 0.8, lambda = 1e-3;
  const Matrix reference = naive_krr(train, test.X, sigma, lambda);
  struct Case {
    std::string flags;
    FitOptions options;
    double tolerance;  // relative distance to the naive KRR, < 0: not compared
  };
  FitOptions exact;
  exact.exact.tiles.tile_size = 32;
  FitOptions nystrom;  // m = n centres: the exact solution, in another algorithm
  nystrom.solver = SolverKind::Nystrom;
  nystrom.nystrom.rank = train.size();
  FitOptions rff;
  rff.solver = SolverKind::RandomFeatures;
  rff.features.features = 400;
  rff.features.seed = 5;
  FitOptions sparse;
  sparse.solver = SolverKind::SparseLowRank;
  sparse.sparse.rank = 20;
  sparse.sparse.centres.seed = 3;
  const Case cases[] = {
      {"--tile-size 32", exact, 1e-9},
      {"--solver nystrom --rank 131", nystrom, 1e-6},
      {"--solver rff --rank 400 --seed 5", rff, -1},
      {"--solver sparse-lowrank --rank 20 --taper-radius 10 --seed 3", sparse, -1},
  };
  for (Case c : cases) {
    SCOPED_TRACE(c.flags);
    const CliResult fit = run_cli(dir, "fit --data train.csv --kernel rbf --sigma 0.8 --lambda 1e-3 --model m.dkm " + c.flags);
    ASSERT_EQ(fit.code, 0) << fit.err;
    EXPECT_NE(fit.out.find("131 samples, d = 5, k = 2"), std::string::npos) << fit.out;
    const CliResult pred = run_cli(dir, "predict --model m.dkm --data inputs.csv --out pred.csv");
    ASSERT_EQ(pred.code, 0) << pred.err;
    const auto [header, got] = read_predictions(dir.file("pred.csv"));
    EXPECT_EQ(header, "y1,y2");
    ASSERT_EQ(got.rows(), 23);
    ASSERT_EQ(got.cols(), 2);
    // the library call with the same options gives the same model
    JointSpec spec;
    spec.kernel.type = KernelType::Rbf;
    spec.kernel.sigma = sigma;
    spec.lambda = lambda;
    spec.taper_radius = c.options.solver == SolverKind::SparseLowRank ? 10.0 : 0.0;
    c.options.joints = {spec};
    const FitResult lib = fit_model(train, c.options);
    ASSERT_EQ(lib.status, Status::Successful) << lib.message;
    EXPECT_EQ(lib.model.inputs, 5);
    const Matrix want = lib.model.predict(test.X);
    EXPECT_LE((got - want).norm(), 1e-14 * want.norm());
    if (c.tolerance > 0) {
      EXPECT_LE((got - reference).norm(), c.tolerance * reference.norm());
    }
    EXPECT_LE((got - reference).norm(), 0.1 * reference.norm());  // every solver approximates KRR
    const Model model = load_model(dir.file("m.dkm"));
    EXPECT_EQ(model.inputs, 5);
    EXPECT_EQ(model.dof, 2);
  }
  // the full x..,y.. file: the same predictions and an error table per output
  const CliResult full = run_cli(dir, "predict --model m.dkm --data test.csv --out full.csv");
  ASSERT_EQ(full.code, 0) << full.err;
  EXPECT_NE(full.out.find("y2 "), std::string::npos) << full.out;
  EXPECT_TRUE((read_predictions(dir.file("full.csv")).second.array() ==
               read_predictions(dir.file("pred.csv")).second.array()).all());
}

TEST_F(GeneralCli, CrossValidationChoosesPerOutput) {
  const CliResult fit = run_cli(dir, "fit --data train.csv --kernel rbf --cv 3 --lambda-grid 1e-4,1e-2 --model m.dkm");
  ASSERT_EQ(fit.code, 0) << fit.err;
  EXPECT_NE(fit.out.find("\ny1 "), std::string::npos) << fit.out;
  EXPECT_NE(fit.out.find("\ny2 "), std::string::npos) << fit.out;
  EXPECT_NE(fit.out.find("inputs scaled"), std::string::npos) << fit.out;
  EXPECT_EQ(load_model(dir.file("m.dkm")).inputs, 5);
}

TEST_F(GeneralCli, LayoutErrors) {
  const std::string fit = "fit --data train.csv --lambda 1e-3 --model m.dkm --kernel ";
  for (const std::string kernel : {"pol", "rbfs", "mkl"}) {
    expect_failure(dir, fit + kernel, "m.dkm",
                   "dynkern fit: error: --kernel " + std::string(kernel) +
                       " needs the robot layout q1..qN,qd1..qdN,qdd1..qddN,tau1..tauN; train.csv has general columns");
  }
  expect_failure(dir, fit + "rbf --ignore-q 1", "m.dkm", "--ignore-q needs the robot layout");
  expect_failure(dir, "fit --data train.csv --lambda 1,2,3 --model m.dkm --kernel rbf", "m.dkm", "--lambda: expected 1 value or k = 2 values (one per output)");
  // a model of general data and a robot file, and the other way round
  ASSERT_EQ(run_cli(dir, fit + "rbf").code, 0);
  write_dataset_csv(dir.file("robot.csv"), testing::wave_dataset(20, 2, 0.0));
  expect_failure(dir, "predict --model m.dkm --data robot.csv --out p.csv", "p.csv",
                 "robot.csv: N = 2 joints, but the model m.dkm has d = 5 inputs and k = 2 outputs");
  Dataset narrow = general_dataset(10, 4, 2, 1);
  write_dataset_csv(dir.file("narrow.csv"), narrow);
  expect_failure(dir, "predict --model m.dkm --data narrow.csv --out p.csv", "p.csv", "d = 4 inputs and k = 2 outputs");
  ASSERT_EQ(run_cli(dir, "fit --data robot.csv --kernel rbf --lambda 1e-3 --model r.dkm").code, 0);
  expect_failure(dir, "predict --model r.dkm --data inputs.csv --out p.csv", "p.csv",
                 "inputs.csv: d = 5 inputs, but the model r.dkm has N = 2 joints");
}

}  // namespace
}  // namespace dynkern
