// The command-line tool end to end: fit -> predict, and every bad input of the core issue.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <filesystem>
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
using testing::wave_dataset;
using testing::write_text;

using testing::read_predictions;

TEST(Cli, FitPredictRoundTrip) {
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), wave_dataset(300, 2, 0.0));
  const Dataset test = wave_dataset(40, 2, 1.0);
  write_dataset_csv(dir.file("test.csv"), test);
  for (const char* kernel : {"pol --sigma 0.5", "rbf --sigma 2", "rbfs --sigma 2", "mkl --sigma 0.5 --sigma-rbfs 2 --delta 0.3"}) {
    const CliResult fit = run_cli(dir, std::string("fit --data train.csv --kernel ") + kernel + " --lambda 1e-4 --model m.dkm");
    ASSERT_EQ(fit.code, 0) << fit.err;
    const CliResult pred = run_cli(dir, "predict --model m.dkm --data test.csv --out pred.csv");
    ASSERT_EQ(pred.code, 0) << pred.err;
    EXPECT_NE(pred.out.find("tau2"), std::string::npos);
    EXPECT_NE(pred.out.find("all"), std::string::npos);
    // The file holds exactly the library's predictions (17 significant digits round-trip).
    const Matrix expected = load_model(dir.file("m.dkm")).predict(test.X);
    const Matrix got = read_predictions(dir.file("pred.csv"), 2);
    ASSERT_EQ(got.rows(), 40);
    EXPECT_TRUE((got.array() == expected.array()).all()) << kernel;
  }
  // Without tau columns: predictions, no error table.
  Dataset inputs = test;
  inputs.tau.resize(0, 0);
  write_dataset_csv(dir.file("inputs.csv"), inputs);
  const CliResult pred = run_cli(dir, "predict --model m.dkm --data inputs.csv --out p2.csv");
  ASSERT_EQ(pred.code, 0) << pred.err;
  EXPECT_EQ(pred.out.find("all"), std::string::npos);
  EXPECT_EQ(read_predictions(dir.file("p2.csv"), 2).rows(), 40);
}

// Every kernel and preprocessing flag of `fit` reaches the library: the
// CLI's model predicts what `fit_model` with the same options predicts, and
// changing any one flag changes the model.
TEST(Cli, FitFlagsGiveTheModelOfTheLibraryCall) {
  TempDir dir;
  const Dataset train = wave_dataset(120, 3, 0.0);
  const Dataset test = wave_dataset(30, 3, 0.7);
  write_dataset_csv(dir.file("train.csv"), train);
  const std::string base = "fit --data train.csv --kernel mkl --lambda 1e-3 --model m.dkm";
  const std::string flags = " --sigma 0.7 --sigma-rbfs 2.5 --delta 0.3 --ignore-q 1 --scale-inputs --standardize-targets";
  ASSERT_EQ(run_cli(dir, base + flags).code, 0);
  const Matrix cli = load_model(dir.file("m.dkm")).predict(test.X);
  FitOptions o;
  JointSpec spec;
  spec.kernel.type = KernelType::Mkl;
  spec.kernel.sigma = 0.7;
  spec.kernel.sigma_rbfs = 2.5;
  spec.kernel.delta = 0.3;
  spec.kernel.ignore_q = {1};
  spec.lambda = 1e-3;
  o.joints = {spec};
  o.scale_inputs = o.standardize_targets = true;
  const FitResult lib = fit_model(train, o);
  ASSERT_EQ(lib.status, Status::Successful);
  const Matrix want = lib.model.predict(test.X);
  EXPECT_LT((cli - want).norm(), 1e-12 * want.norm());
  for (const std::string& changed :
       {std::string(" --sigma 0.9 --sigma-rbfs 2.5 --delta 0.3 --ignore-q 1 --scale-inputs --standardize-targets"),
        std::string(" --sigma 0.7 --sigma-rbfs 3.5 --delta 0.3 --ignore-q 1 --scale-inputs --standardize-targets"),
        std::string(" --sigma 0.7 --sigma-rbfs 2.5 --delta 0.6 --ignore-q 1 --scale-inputs --standardize-targets"),
        std::string(" --sigma 0.7 --sigma-rbfs 2.5 --delta 0.3 --scale-inputs --standardize-targets"),
        std::string(" --sigma 0.7 --sigma-rbfs 2.5 --delta 0.3 --ignore-q 1 --standardize-targets"),
        std::string(" --sigma 0.7 --sigma-rbfs 2.5 --delta 0.3 --ignore-q 1 --scale-inputs")}) {
    ASSERT_EQ(run_cli(dir, base + changed).code, 0) << changed;
    const Matrix other = load_model(dir.file("m.dkm")).predict(test.X);
    EXPECT_GT((other - cli).norm(), 1e-6 * cli.norm()) << "no effect:" << changed;
  }
}

TEST(Cli, BadDataFiles) {
  TempDir dir;
  const std::string head = "q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2\n";
  const std::string row = "0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8\n";
  struct Case {
    std::string text;
    std::string message;
  };
  const Case cases[] = {
      {"q1,q2,qd1,qd2,qdd1,tau1,tau2\n0,0,0,0,0,0,0\n", "missing column 'qdd2'"},
      {"q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2,extra\n" + row, "unknown column 'extra'"},
      {"q1,q2,qd1,qd2,qdd1,qdd2,tau1,torque2\n" + row, "unknown column 'torque2'"},
      {head + row + "0.1,0.2,0.3\n", "train.csv:3: short row"},
      {head + row + "0.1,0.2,0.3,zz,0.5,0.6,0.7,0.8\n", "train.csv:3: column 'qd2': not a number ('zz')"},
      {head + "0.1,0.2,0.3,0.4,nan,0.6,0.7,0.8\n", "train.csv:2: column 'qdd1': NaN"},
      {head + "0.1,0.2,0.3,0.4,0.5,0.6,0.7,-inf\n", "train.csv:2: column 'tau2': infinite"},
      {"", "empty file"},
      {head, "no data rows"},
      {"q1,q2,qd1,qd2,qdd1,qdd2\n0.1,0.2,0.3,0.4,0.5,0.6\n", "no torque columns"},
  };
  for (const Case& c : cases) {
    write_text(dir.file("train.csv"), c.text);
    expect_failure(dir, "fit --data train.csv --kernel rbf --sigma 1 --lambda 1e-3 --model m.dkm", "m.dkm", c.message);
  }
  expect_failure(dir, "fit --data nosuch.csv --kernel rbf --lambda 1e-3 --model m.dkm", "m.dkm", "cannot read 'nosuch.csv'");
}

TEST(Cli, BadParameters) {
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), wave_dataset(30, 2, 0.0));
  const std::string fit = "fit --data train.csv --model m.dkm ";
  expect_failure(dir, fit + "--kernel rbf --sigma 0 --lambda 1e-3", "m.dkm", "--sigma: expected a finite value > 0, got 0");
  expect_failure(dir, fit + "--kernel pol --sigma -2 --lambda 1e-3", "m.dkm", "--sigma: expected a finite value > 0, got -2");
  expect_failure(dir, fit + "--kernel mkl --sigma-rbfs 0 --lambda 1e-3", "m.dkm", "--sigma-rbfs");
  expect_failure(dir, fit + "--kernel rbf --lambda -1e-3", "m.dkm", "--lambda: expected a finite value >= 0, got -0.001");
  expect_failure(dir, fit + "--kernel mkl --delta 1.5 --lambda 1e-3", "m.dkm", "--delta: expected a value in [0, 1], got 1.5");
  expect_failure(dir, fit + "--kernel mkl --delta -0.1 --lambda 1e-3", "m.dkm", "--delta");
  expect_failure(dir, fit + "--kernel gauss --lambda 1e-3", "m.dkm", "kernel: expected one of pol, rbf, rbfs, mkl, got 'gauss'");
  expect_failure(dir, fit + "--kernel rbf --lambda 1e-3,1e-2,1e-1", "m.dkm", "--lambda: expected 1 value or N = 2 values");
  expect_failure(dir, fit + "--kernel rbf --lambda abc", "m.dkm", "--lambda");
  expect_failure(dir, fit + "--kernel rbf --lambda 1e-3 --ignore-q 3", "m.dkm", "ignore_q");
  // Duplicate samples make K singular: λ = 0 is a clear numerical error, not a NaN model.
  Dataset dup = wave_dataset(30, 2, 0.0);
  dup.X.row(7) = dup.X.row(3);
  dup.tau.row(7) = dup.tau.row(3);
  write_dataset_csv(dir.file("dup.csv"), dup);
  expect_failure(dir, "fit --data dup.csv --model m.dkm --kernel rbf --lambda 0", "m.dkm", "increase lambda");
}

TEST(Cli, BadModelFiles) {
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), wave_dataset(30, 2, 0.0));
  write_dataset_csv(dir.file("test3.csv"), wave_dataset(10, 3, 0.0));
  ASSERT_EQ(run_cli(dir, "fit --data train.csv --kernel rbfs --sigma 2 --lambda 1e-3 --model m.dkm").code, 0);
  const std::string good = testing::read_text(dir.file("m.dkm"));
  const std::string predict = "predict --data train.csv --out p.csv --model ";
  write_text(dir.file("trunc.dkm"), good.substr(0, good.size() / 2));
  expect_failure(dir, predict + "trunc.dkm", "p.csv", "truncated");
  std::string bad = good;
  bad[bad.size() - 5] ^= 1;
  write_text(dir.file("corrupt.dkm"), bad);
  expect_failure(dir, predict + "corrupt.dkm", "p.csv", "checksum");
  expect_failure(dir, predict + "train.csv", "p.csv", "not a dynkern model file");
  expect_failure(dir, predict + "none.dkm", "p.csv", "cannot read 'none.dkm'");
  expect_failure(dir, "predict --data test3.csv --out p.csv --model m.dkm", "p.csv", "N = 3 joints, but the model m.dkm has N = 2");
}

// A CSV with a header: the header and the values.
std::pair<std::vector<std::string>, Matrix> read_table(const std::string& path) {
  std::istringstream in(testing::read_text(path));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) header.push_back(cell);
  std::vector<double> values;
  Index rows = 0;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) values.push_back(std::stod(cell));
    ++rows;
  }
  Matrix m(rows, static_cast<Index>(header.size()));
  for (Index i = 0; i < rows; ++i) {
    for (Index j = 0; j < m.cols(); ++j) m(i, j) = values[static_cast<std::size_t>(i * m.cols() + j)];
  }
  return {header, m};
}

// predict --std / --interval write the library's predict_with_std, in the
// documented columns; without the factors they refuse in one line.
TEST(Cli, PredictStdAndInterval) {
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), wave_dataset(200, 2, 0.0));
  const Dataset test = wave_dataset(30, 2, 1.0);
  write_dataset_csv(dir.file("test.csv"), test);
  for (const char* solver : {"exact", "nystrom --rank 50", "rff --rank 60"}) {
    SCOPED_TRACE(solver);
    const CliResult fit = run_cli(dir, std::string("fit --data train.csv --kernel rbfs --sigma 2 --lambda 1e-3,2e-3 "
                                                   "--store-variance --model m.dkm --solver ") + solver);
    ASSERT_EQ(fit.code, 0) << fit.err;
    EXPECT_NE(fit.out.find("variance: signal s^2 "), std::string::npos) << fit.out;
    EXPECT_NE(fit.out.find("factors stored"), std::string::npos) << fit.out;
    const Model model = load_model(dir.file("m.dkm"));
    for (const char* kind : {"", " latent", " predictive"}) {
      const CliResult pred =
          run_cli(dir, std::string("predict --model m.dkm --data test.csv --out p.csv --interval 0.95 --std") + kind);
      ASSERT_EQ(pred.code, 0) << pred.err;
      const auto [header, values] = read_table(dir.file("p.csv"));
      EXPECT_EQ(header, (std::vector<std::string>{"tau1", "tau2", "std1", "std2", "lo1", "lo2", "hi1", "hi2"}));
      const PredictionWithStd want =
          model.predict_with_std(test.X, std::string(kind) == " latent" ? Uncertainty::Latent : Uncertainty::Predictive);
      EXPECT_TRUE(values.leftCols(2) == want.mean);
      EXPECT_TRUE(values.middleCols(2, 2) == want.std);
      // Φ⁻¹(0.975) = 1.959963984540054…
      const Matrix half = 1.959963984540054 * want.std;
      EXPECT_LE((values.middleCols(4, 2) - (want.mean - half)).cwiseAbs().maxCoeff(), 1e-14 * (1 + want.mean.cwiseAbs().maxCoeff()));
      EXPECT_LE((values.rightCols(2) - (want.mean + half)).cwiseAbs().maxCoeff(), 1e-14 * (1 + want.mean.cwiseAbs().maxCoeff()));
    }
  }
  // --interval alone: tau, lo, hi; other levels use their own quantile (Φ⁻¹(0.95) = 1.6448536269514722).
  ASSERT_EQ(run_cli(dir, "predict --model m.dkm --data test.csv --out q.csv --interval 0.9").code, 0);
  const auto [h90, v90] = read_table(dir.file("q.csv"));
  EXPECT_EQ(h90, (std::vector<std::string>{"tau1", "tau2", "lo1", "lo2", "hi1", "hi2"}));
  const PredictionWithStd p = load_model(dir.file("m.dkm")).predict_with_std(test.X);
  EXPECT_LE((v90.rightCols(2) - (p.mean + 1.6448536269514722 * p.std)).cwiseAbs().maxCoeff(), 1e-13);
  // Without the factors, or with a bad level or kind: one line, no output.
  ASSERT_EQ(run_cli(dir, "fit --data train.csv --kernel rbfs --sigma 2 --lambda 1e-3 --model plain.dkm").code, 0);
  expect_failure(dir, "predict --model plain.dkm --data test.csv --out p2.csv --std", "p2.csv",
                 "plain.dkm: no predictive variance stored (fitted without SolverOptions::store_variance, fit --store-variance)");
  expect_failure(dir, "predict --model plain.dkm --data test.csv --out p2.csv --interval 0.95", "p2.csv", "--store-variance");
  expect_failure(dir, "predict --model m.dkm --data test.csv --out p2.csv --interval 1.5", "p2.csv",
                 "--interval: expected a coverage probability in (0, 1)");
  expect_failure(dir, "predict --model m.dkm --data test.csv --out p2.csv --std wide", "p2.csv",
                 "--std: expected latent or predictive (no value: predictive), got 'wide'");
  // A format-1 model: no variance record at all.
  std::filesystem::copy_file(std::string(DYNKERN_SOURCE_DIR) + "/tests/fixtures/model-v1/exact-rbfs.dkm", dir.file("v1.dkm"));
  expect_failure(dir, "predict --model v1.dkm --data test.csv --out p2.csv --std", "p2.csv", "v1.dkm: no predictive variance");
}

}  // namespace
}  // namespace dynkern
