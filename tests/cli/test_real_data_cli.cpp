// dynkern predict --metrics-out / --exclude-rows-of (docs/real-data.md) against
// naive recomputation from the model's own predictions and a naive row search.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "dynkern/io/csv.hpp"
#include "dynkern/io/duplicates.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/model/scaling.hpp"
#include "dynkern/selection/cv.hpp"
#include <nlohmann/json.hpp>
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

TEST(RealDataCli, CvScalesInputsByDefaultRawTurnsItOff) {
  TempDir dir;
  const Dataset train = arm_like(120, 0.0);
  write_dataset_csv(dir.file("train.csv"), train);
  const std::string cv = "fit --data train.csv --kernel rbfs --cv 2 --sigma-grid 20,80 --lambda-grid 1e-3 --model m.dkm";
  struct Case {
    std::string flags;
    bool inputs, targets;
  };
  for (const Case& c : {Case{"", true, false}, Case{"--raw", false, false}, Case{"--standardize-targets", true, true},
                        Case{"--raw --standardize-targets", false, true}}) {
    const CliResult fit = run_cli(dir, cv + " " + c.flags);
    ASSERT_EQ(fit.code, 0) << c.flags << ": " << fit.err;
    const Model m = load_model(dir.file("m.dkm"));
    EXPECT_EQ(!m.input.empty(), c.inputs) << c.flags;
    EXPECT_EQ(!m.target.empty(), c.targets) << c.flags;
    if (c.inputs) {
      // The scaling is the training standard deviation of qd, qdd (q stays in radians for rbfs).
      const InputScaling want = InputScaling::fit(train.X, KernelType::Rbfs);
      EXPECT_TRUE((m.input.divisor.array() == want.divisor.array()).all()) << c.flags;
      for (int col = 0; col < 7; ++col) EXPECT_EQ(m.input.divisor[col], 1.0);
    }
    if (c.targets) {
      for (int j = 0; j < 7; ++j) {
        const double mean = train.tau.col(j).mean();
        const double sd = std::sqrt((train.tau.col(j).array() - mean).square().mean());
        EXPECT_NEAR(m.target.offset[j], mean, 1e-12 * (std::abs(mean) + sd));
        EXPECT_NEAR(m.target.scale[j], sd, 1e-12 * sd);
      }
    }
    EXPECT_NE(fit.out.find(c.inputs ? "inputs scaled" : "raw inputs"), std::string::npos) << fit.out;
  }
  // Without --cv nothing changes: raw unless asked; --raw is refused there.
  ASSERT_EQ(run_cli(dir, "fit --data train.csv --kernel rbfs --sigma 20 --lambda 1e-3 --model m.dkm").code, 0);
  EXPECT_TRUE(load_model(dir.file("m.dkm")).input.empty());
  EXPECT_TRUE(load_model(dir.file("m.dkm")).target.empty());
  const CliResult raw = run_cli(dir, "fit --data train.csv --kernel rbfs --sigma 20 --lambda 1e-3 --raw --model m.dkm");
  EXPECT_EQ(raw.code, 1);
  EXPECT_NE(raw.err.find("--raw needs --cv"), std::string::npos) << raw.err;
  const CliResult both = run_cli(dir, cv + " --raw --scale-inputs");
  EXPECT_EQ(both.code, 1);
  EXPECT_NE(both.err.find("--raw and --scale-inputs"), std::string::npos) << both.err;
}

TEST(RealDataCli, SigmaGridMedianMultiples) {
  TempDir dir;
  const Dataset train = arm_like(90, 0.3);
  write_dataset_csv(dir.file("train.csv"), train);
  const CliResult fit = run_cli(dir, "fit --data train.csv --kernel rbf --cv 2 --sigma-grid-median 0.125,2 --lambda-grid 1e-2 --model m.dkm");
  ASSERT_EQ(fit.code, 0) << fit.err;
  // The grid recorded in the model is the multiples times the median heuristic of the scaled inputs.
  const nlohmann::json info = nlohmann::json::parse(load_model(dir.file("m.dkm")).info_json);
  const std::vector<double> recorded = info["cv"]["grid"]["sigma"].get<std::vector<double>>();
  CvGrid g;
  g.median_multiples = {0.125, 2.0};
  const Matrix X = InputScaling::fit(train.X, KernelType::Rbf).apply(train.X);
  const CvGrid want = g.with_defaults(KernelType::Rbf, X, JointSelection(7));
  ASSERT_EQ(recorded.size(), 2u);
  EXPECT_EQ(recorded, want.sigma);
  EXPECT_DOUBLE_EQ(recorded[1] / recorded[0], 16.0);
  // Conflicts and misuse are errors naming the options.
  const std::string base = "fit --data train.csv --cv 2 --lambda-grid 1e-2 --model m.dkm --sigma-grid-median 1,4 ";
  const CliResult both = run_cli(dir, base + "--kernel rbf --sigma-grid 1,2");
  EXPECT_EQ(both.code, 1);
  EXPECT_NE(both.err.find("--sigma-grid-median and --sigma/--sigma-grid both given"), std::string::npos) << both.err;
  const CliResult pol = run_cli(dir, base + "--kernel pol");
  EXPECT_EQ(pol.code, 1);
  EXPECT_NE(pol.err.find("pol"), std::string::npos) << pol.err;
  const CliResult neg = run_cli(dir, "fit --data train.csv --cv 2 --kernel rbfs --sigma-grid-median 1,-4 --model m.dkm");
  EXPECT_EQ(neg.code, 1);
  EXPECT_NE(neg.err.find("median multiples"), std::string::npos) << neg.err;
  const CliResult nocv = run_cli(dir, "fit --data train.csv --kernel rbfs --lambda 1 --sigma-grid-median 1 --model m.dkm");
  EXPECT_EQ(nocv.code, 1);
  EXPECT_NE(nocv.err.find("need --cv"), std::string::npos) << nocv.err;
}

// scripts/real_data_study.sh + real_data_report.py end to end on a tiny data folder named like
// the SARCOS set (so the script also reports the non-duplicate test rows).
TEST(RealDataCli, StudyScriptAndReport) {
  TempDir dir;
  const std::string data = dir.file("data/sarcos-ias-real");
  std::filesystem::create_directories(data);
  const Dataset train = arm_like(90, 0.0);
  const Dataset fresh = arm_like(24, 0.9);
  Dataset test = fresh;
  test.X.conservativeResize(27, Eigen::NoChange);
  test.tau.conservativeResize(27, Eigen::NoChange);
  for (int r = 0; r < 3; ++r) {  // 3 copies of training rows
    test.X.row(24 + r) = train.X.row(10 * r);
    test.tau.row(24 + r) = train.tau.row(10 * r);
  }
  write_dataset_csv(data + "/train.csv", train);
  write_dataset_csv(data + "/test.csv", test);
  const std::string src = DYNKERN_SOURCE_DIR;
  const std::string cmd = "cd '" + dir.path().string() + "' && DYNKERN='" + testing::cli_path() + "' bash '" + src +
                          "/scripts/real_data_study.sh' --data-dir data --out out --datasets sarcos-ias-real "
                          "--kernels pol,rbfs,mkl --solvers exact,nystrom-20 --no-docs > study.out 2> study.err";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::read_text(dir.file("study.err"));
  const std::string out = dir.file("out/sarcos-ias-real/");
  for (const char* run : {"pol-exact", "rbfs-exact", "mkl-exact", "pol-nystrom-20", "rbfs-nystrom-20", "mkl-nystrom-20", "linear-ls"}) {
    auto m = read_metrics(out + run + ".metrics.csv");
    ASSERT_EQ(m.size(), 2u) << run;
    EXPECT_EQ(m["all"]["mean"][0], 27.0) << run;
    EXPECT_EQ(m["not-in-reference"]["mean"][0], 24.0) << run;  // C++ and Python dedup agree
  }
  // mkl used the sigma pol chose most often (ties: the smallest) and rbfs's likewise.
  auto mode = [](const std::string& log, int column) {
    std::istringstream in(testing::read_text(log));
    std::map<double, int> count;
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("tau", 0) != 0) continue;
      std::istringstream f(line);
      std::string w;
      std::vector<std::string> words;
      while (f >> w) words.push_back(w);
      count[std::stod(words[static_cast<std::size_t>(column)])]++;
    }
    double best = 0;
    int n = -1;
    for (const auto& [v, c] : count) {
      if (c > n) {
        best = v;
        n = c;
      }
    }
    return best;
  };
  EXPECT_DOUBLE_EQ(mode(out + "mkl-exact.fit.log", 1), mode(out + "pol-exact.fit.log", 1));
  EXPECT_NEAR(mode(out + "mkl-exact.fit.log", 2), mode(out + "rbfs-exact.fit.log", 1), 1e-4 * mode(out + "rbfs-exact.fit.log", 1));
  // The report replaces exactly the marked part of a document.
  testing::write_text(dir.file("doc.md"), "# head\n<!-- BEGIN GENERATED TABLES -->\nstale-table-xyz\n<!-- END GENERATED TABLES -->\ntail\n");
  const std::string report = "cd '" + dir.path().string() + "' && /usr/bin/python3 '" + src +
                             "/scripts/real_data_report.py' out --docs doc.md > report.md";
  ASSERT_EQ(std::system(report.c_str()), 0);
  const std::string doc = testing::read_text(dir.file("doc.md"));
  EXPECT_EQ(doc.rfind("# head\n<!-- BEGIN GENERATED TABLES -->\n", 0), 0u) << doc;
  EXPECT_EQ(doc.find("stale-table-xyz"), std::string::npos);
  EXPECT_NE(doc.find("| pol | exact |"), std::string::npos) << doc;
  EXPECT_NE(doc.find("| mkl | Nyström m=20 |"), std::string::npos) << doc;
  EXPECT_NE(doc.find("on the 24 test rows that are not exact copies"), std::string::npos) << doc;
  EXPECT_NE(doc.find("<!-- END GENERATED TABLES -->\ntail\n"), std::string::npos) << doc;
}

}  // namespace
}  // namespace dynkern
