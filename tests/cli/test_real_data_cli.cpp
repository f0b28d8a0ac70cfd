// dynkern predict --metrics-out / --exclude-rows-of (docs/real-data.md) against
// naive recomputation from the model's own predictions and a naive row search.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>

#include "dynkern/io/csv.hpp"
#include "dynkern/io/duplicates.hpp"
#include "dynkern/model/model_io.hpp"
#include "support/cli.hpp"

namespace dynkern {
namespace {

using testing::CliResult;
using testing::run_cli;
using testing::TempDir;

// 7 joints like the real arms, torques of very different scales (0.1 .. 60).
Dataset arm_like(Index n, double phase) {
  Dataset d;
  d.dof = 7;
  d.X.resize(n, 21);
  d.tau.resize(n, 7);
  for (Index i = 0; i < n; ++i) {
    for (int c = 0; c < 21; ++c) d.X(i, c) = (c < 7 ? 1.5 : 10.0) * std::sin(phase + 0.37 * static_cast<double>(i) * (c + 1) + c);
    for (int j = 0; j < 7; ++j) {
      const double scale = j == 0 ? 60.0 : (j == 4 ? 0.1 : 5.0);
      d.tau(i, j) = scale * (std::cos(d.X(i, j)) + 0.05 * d.X(i, 14 + j)) + (j == 1 ? 20.0 : 0.0);
    }
  }
  return d;
}

// subset -> joint -> {n, mse, nmse}
std::map<std::string, std::map<std::string, std::vector<double>>> read_metrics(const std::string& path) {
  std::istringstream in(testing::read_text(path));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "subset,joint,n,mse,nmse,rms,pe");
  std::map<std::string, std::map<std::string, std::vector<double>>> out;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    EXPECT_EQ(f.size(), 7u) << line;
    if (f.size() != 7u) continue;
    out[f[0]][f[1]] = {std::stod(f[2]), std::stod(f[3]), std::stod(f[4])};
  }
  return out;
}

// Naive nMSE of rows `rows` for joint j: mean squared error over the variance of those targets.
double naive_nmse(const Matrix& pred, const Matrix& tau, const std::vector<Index>& rows, int j) {
  double se = 0, sum = 0;
  for (Index i : rows) {
    se += (pred(i, j) - tau(i, j)) * (pred(i, j) - tau(i, j));
    sum += tau(i, j);
  }
  const double mean = sum / static_cast<double>(rows.size());
  double var = 0;
  for (Index i : rows) var += (tau(i, j) - mean) * (tau(i, j) - mean);
  return se / var;  // the 1/n factors cancel
}

TEST(RealDataCli, MetricsOnAllAndNonDuplicateRows) {
  TempDir dir;
  const Dataset train = arm_like(200, 0.0);
  write_dataset_csv(dir.file("train.csv"), train);
  // Test: 31 fresh rows, then training rows 3, 50, 199 and 3 again (4 duplicates).
  const Dataset fresh = arm_like(31, 0.7);
  Dataset test;
  test.dof = 7;
  test.X.resize(35, 21);
  test.tau.resize(35, 7);
  test.X.topRows(31) = fresh.X;
  test.tau.topRows(31) = fresh.tau;
  const std::vector<Index> dup = {3, 50, 199, 3};
  for (int r = 0; r < 4; ++r) {
    test.X.row(31 + r) = train.X.row(dup[static_cast<std::size_t>(r)]);
    test.tau.row(31 + r) = train.tau.row(dup[static_cast<std::size_t>(r)]);
  }
  write_dataset_csv(dir.file("test.csv"), test);
  const CliResult fit = run_cli(dir, "fit --data train.csv --kernel rbfs --sigma 20 --lambda 1e-3 --scale-inputs --standardize-targets --model m.dkm");
  ASSERT_EQ(fit.code, 0) << fit.err;
  const CliResult pred =
      run_cli(dir, "predict --model m.dkm --data test.csv --out p.csv --exclude-rows-of train.csv --metrics-out metrics.csv");
  ASSERT_EQ(pred.code, 0) << pred.err;
  EXPECT_NE(pred.out.find("31 of 35 (4 rows are exact duplicates)"), std::string::npos) << pred.out;

  const Matrix p = load_model(dir.file("m.dkm")).predict(test.X);
  auto metrics = read_metrics(dir.file("metrics.csv"));
  ASSERT_EQ(metrics.size(), 2u);
  std::vector<Index> all(35), fresh_rows(31);
  for (Index i = 0; i < 35; ++i) all[static_cast<std::size_t>(i)] = i;
  for (Index i = 0; i < 31; ++i) fresh_rows[static_cast<std::size_t>(i)] = i;
  for (const auto& [subset, rows] : {std::pair{std::string("all"), all}, std::pair{std::string("not-in-reference"), fresh_rows}}) {
    const auto& m = metrics[subset];
    ASSERT_EQ(m.size(), 8u) << subset;
    double mean = 0;
    for (int j = 0; j < 7; ++j) {
      const std::vector<double>& row = m.at(std::to_string(j + 1));
      EXPECT_EQ(row[0], static_cast<double>(rows.size()));
      const double want = naive_nmse(p, test.tau, rows, j);
      EXPECT_NEAR(row[2], want, 1e-10 * want) << subset << " joint " << j + 1;
      mean += want / 7;
    }
    EXPECT_NEAR(m.at("mean")[2], mean, 1e-10 * mean) << subset;
  }
  // The duplicates are fitted closely, so dropping them must raise the error.
  EXPECT_GT(metrics["not-in-reference"]["mean"][1], metrics["all"]["mean"][1]);
}

TEST(RealDataCli, MetricsOptionsNeedTorques) {
  TempDir dir;
  Dataset train = arm_like(40, 0.0);
  write_dataset_csv(dir.file("train.csv"), train);
  train.tau.resize(0, 0);
  write_dataset_csv(dir.file("inputs.csv"), train);
  ASSERT_EQ(run_cli(dir, "fit --data train.csv --kernel rbfs --sigma 20 --lambda 1e-3 --model m.dkm").code, 0);
  const CliResult r = run_cli(dir, "predict --model m.dkm --data inputs.csv --out p.csv --metrics-out x.csv");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("need torque columns"), std::string::npos) << r.err;
  const CliResult missing = run_cli(dir, "predict --model m.dkm --data train.csv --out p.csv --exclude-rows-of nope.csv");
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.err.find("nope.csv"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace dynkern
