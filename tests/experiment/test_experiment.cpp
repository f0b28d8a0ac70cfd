// The experiment pipeline on a tiny configuration: files, columns, determinism and resuming.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "dynkern/core/error.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/experiment/experiment.hpp"
#include "support/cli.hpp"
#include "support/temp_dir.hpp"

namespace dynkern {
namespace {

using testing::read_text;
using testing::TempDir;
using testing::write_text;

ExperimentConfig tiny() {
  ExperimentConfig c;
  c.dofs = {1, 2};
  c.robots = 1;
  c.train = 90;
  c.test = 40;
  for (CvGrid& g : c.grids) {
    g.sigma = {1.0, 8.0};
    g.lambda = {1e-8, 1e-3};
  }
  // mkl inherits its σ values from the pol and rbfs searches of the same unit.
  c.grids[static_cast<int>(KernelType::Mkl)].sigma = {};
  c.grids[static_cast<int>(KernelType::Mkl)].delta = {0.5};
  return c;
}

std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

bool same_results(const ResultRow& a, const ResultRow& b) {
  return a.condition == b.condition && a.dof == b.dof && a.robot == b.robot && a.kernel == b.kernel &&
         a.variant == b.variant && a.rms == b.rms && a.pe == b.pe && a.rms_clean == b.rms_clean &&
         a.pe_clean == b.pe_clean && a.sigma == b.sigma && a.lambda == b.lambda;
}

TEST(Experiment, WritesEveryFileWithTheRightColumns) {
  TempDir dir;
  const auto rows = run_experiment(tiny(), dir.path().string());
  EXPECT_EQ(rows.size(), 2u * 2u * 4u * 2u);  // conditions × dofs × kernels × variants
  std::string header;
  for (const auto& c : result_columns()) header += (header.empty() ? "" : ",") + c;
  EXPECT_EQ(first_line(dir.file("results.csv")), header);
  for (const char* col : {"condition", "dof", "robot", "kernel", "rms", "pe", "rms_clean", "pe_clean", "sigma",
                          "lambda", "fit_seconds", "predict_us_per_sample", "variant"}) {
    EXPECT_NE(header.find(col), std::string::npos) << col;
  }
  EXPECT_NE(first_line(dir.file("summary.csv")).find("rms_mean"), std::string::npos);
  EXPECT_NE(read_text(dir.file("summary.md")).find("friction-noise: RMS"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir.file("config.json")));
  // The rows read back as written; the ideal rows' clean and noisy errors coincide (no noise).
  const auto back = read_results(dir.file("results.csv"));
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_TRUE(same_results(back[i], rows[i])) << i;
    if (rows[i].condition == Condition::Ideal) {
      EXPECT_EQ(rows[i].rms, rows[i].rms_clean);
    }
    EXPECT_EQ(rows[i].lambda.size(), static_cast<std::size_t>(rows[i].dof));
    EXPECT_GT(rows[i].rms, 0.0);
  }
}

TEST(Experiment, VariantsSideBySideGiveTheRowsOfOneAtATime) {
  // Two threads run the paper and invariant variants side by side (one
  // thread each), one thread runs them in turn: the same rows bit for bit.
  TempDir one, two;
  set_num_threads(1);
  const auto serial = run_experiment(tiny(), one.path().string());
  set_num_threads(2);
  // The progress callback sees both lanes' threads, and its count rises to the total.
  std::set<std::thread::id> threads;
  int last = 0, total = 0;
  bool monotone = true;
  const auto lanes = run_experiment(tiny(), two.path().string(), [&](int done, int all, const std::string&) {
    threads.insert(std::this_thread::get_id());
    monotone = monotone && done == last + 1;
    last = done;
    total = all;
  });
  set_num_threads(0);
  EXPECT_EQ(threads.size(), 2u);
  EXPECT_TRUE(monotone);
  EXPECT_EQ(last, total);
  ASSERT_EQ(serial.size(), lanes.size());
  for (std::size_t i = 0; i < serial.size(); ++i) {
    EXPECT_TRUE(same_results(serial[i], lanes[i])) << i;
    EXPECT_EQ(serial[i].sigma_rbfs, lanes[i].sigma_rbfs) << i;
    EXPECT_EQ(serial[i].delta, lanes[i].delta) << i;
  }
}

TEST(Experiment, ALaneThatThrowsStopsTheRunAndKeepsFinishedRows) {
  TempDir dir;
  set_num_threads(2);
  int calls = 0;
  EXPECT_THROW(run_experiment(tiny(), dir.path().string(),
                              [&](int, int, const std::string& what) {
                                if (++calls == 3) throw std::runtime_error("stop at " + what);
                              }),
               std::runtime_error);
  set_num_threads(0);
  // The units finished before the throw are in results.csv, the rest is not.
  const auto kept = read_results(dir.file("results.csv"));
  EXPECT_GE(kept.size(), 2u * 3u);  // the three finished units, two conditions each
  EXPECT_LT(kept.size(), 2u * 2u * 4u * 2u);
}

TEST(Experiment, RepeatedVariantsKernelsOrDofsAreRefused) {
  ExperimentConfig c = tiny();
  c.variants = {KernelVariant::Paper, KernelVariant::Paper};
  EXPECT_THROW(c.validate(), InvalidArgument);
  c = tiny();
  c.kernels = {KernelType::Pol, KernelType::Rbf, KernelType::Pol};
  EXPECT_THROW(c.validate(), InvalidArgument);
  c = tiny();
  c.dofs = {2, 2};
  EXPECT_THROW(c.validate(), InvalidArgument);
}

TEST(Experiment, ResumingKeepsFinishedRowsAndRecomputesOnlyMissingOnes) {
  TempDir dir;
  const auto original = run_experiment(tiny(), dir.path().string());
  // Mark a finished row (a resumed run must keep it as it is) and drop another (it must be recomputed).
  std::ifstream in(dir.file("results.csv"));
  std::string line;
  std::getline(in, line);
  std::string csv = line + "\n";
  for (int row = 1; std::getline(in, line); ++row) {
    if (row == 7) continue;  // dropped: ideal, N = 1, mkl (paper), whose σ grid is inherited from finished rows
    if (row == 1) {
      std::vector<std::string> f;
      std::stringstream s(line);
      for (std::string item; std::getline(s, item, ',');) f.push_back(item);
      for (int c = 5; c <= 8; ++c) f[static_cast<std::size_t>(c)] = "123";  // rms, pe, rms_clean, pe_clean
      line.clear();
      for (std::size_t c = 0; c < f.size(); ++c) line += (c ? "," : "") + f[c];
    }
    csv += line + "\n";
  }
  testing::write_text(dir.file("results.csv"), csv);
  const auto resumed = run_experiment(tiny(), dir.path().string());
  ASSERT_EQ(resumed.size(), original.size());
  int marked = 0;
  for (std::size_t i = 0; i < resumed.size(); ++i) {
    if (resumed[i].rms == 123.0) {
      ++marked;
      continue;
    }
    // Every other row, including the recomputed one, equals the original bit for bit.
    EXPECT_TRUE(same_results(resumed[i], original[i])) << i;
  }
  EXPECT_EQ(marked, 1);
}

TEST(Experiment, RefusesADirectoryOfAnotherConfiguration) {
  TempDir dir;
  ExperimentConfig c = tiny();
  c.dofs = {1};
  c.kernels = {KernelType::Rbfs};
  run_experiment(c, dir.path().string());
  c.train = 91;
  EXPECT_THROW(run_experiment(c, dir.path().string()), InvalidArgument);
  // More DOFs or kernels with the same settings extend the run instead.
  c.train = 90;
  c.kernels = {KernelType::Rbfs, KernelType::Pol};
  EXPECT_EQ(run_experiment(c, dir.path().string()).size(), 8u);
}

TEST(Experiment, CommandWritesTablesAndPlots) {
  TempDir dir;
  const auto r = testing::run_cli(dir, "experiment --dof 1 --robots 1 --train 60 --test 20 --kernels pol,rbfs --out run");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"results.csv", "summary.csv", "summary.md", "fig1_ideal.png", "fig2_friction_noise.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.file(std::string("run/") + f))) << f;
  }
  EXPECT_NE(r.out.find("summary.md"), std::string::npos);

  // docs/results.md's generator fills its named block from this directory: the
  // table cell for pol at N = 1 is summary.csv's rms_mean, the text around the
  // markers survives, and the figures are copied under the block's name.
  std::ifstream summary(dir.file("run/summary.csv"));
  std::string line, header;
  std::getline(summary, header);
  std::vector<std::string> cols;
  for (std::stringstream hs(header); std::getline(hs, line, ',');) cols.push_back(line);
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
  };
  double pol_rms = -1;
  while (std::getline(summary, line)) {
    std::vector<std::string> f;
    for (std::stringstream ls(line); std::getline(ls, header, ',');) f.push_back(header);
    if (f[col("condition")] == "ideal" && f[col("variant")] == "paper" && f[col("kernel")] == "pol") {
      pol_rms = std::stod(f[col("rms_mean")]);
    }
  }
  ASSERT_GE(pol_rms, 0.0);
  std::filesystem::create_directory(dir.file("docs"));
  write_text(dir.file("docs/results.md"), "before\n<!-- BEGIN GENERATED run -->\nold\n<!-- END GENERATED run -->\nafter\n");
  const std::string report = std::string("/usr/bin/python3 ") + DYNKERN_SOURCE_DIR + "/scripts/results_report.py " +
                             dir.file("run") + " " + dir.file("docs/results.md") + " 2>&1";
  ASSERT_EQ(std::system(report.c_str()), 0) << report;
  const std::string md = read_text(dir.file("docs/results.md"));
  EXPECT_EQ(md.rfind("before\n<!-- BEGIN GENERATED run -->\n", 0), 0u) << md;
  EXPECT_NE(md.find("<!-- END GENERATED run -->\nafter\n"), std::string::npos);
  EXPECT_EQ(md.find("\nold\n"), std::string::npos);
  char cell[64];  // the table's N = 1 row starts with pol's cell (bold when it is the best)
  std::snprintf(cell, sizeof cell, "%.3g (", pol_rms);
  const std::string row = md.substr(md.find("| 1 | "), 40);
  EXPECT_TRUE(row.rfind(std::string("| 1 | ") + cell, 0) == 0 || row.rfind(std::string("| 1 | **") + cell, 0) == 0)
      << cell << "\n" << row;
  EXPECT_TRUE(std::filesystem::exists(dir.file("docs/img/run_fig1_ideal.png")));

  // Without a plotter: the tables are written, one warning line, exit code 0
  // (docs/guide.md, "Plots and child processes").
  const auto unplotted = testing::run_cli(
      dir, "experiment --dof 1 --robots 1 --train 30 --test 10 --kernels pol --variants paper --conditions ideal "
           "--python /nonexistent/python3 --out run3");
  ASSERT_EQ(unplotted.code, 0) << unplotted.err;
  EXPECT_TRUE(std::filesystem::exists(dir.file("run3/summary.md")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("run3/fig1_ideal.png")));
  EXPECT_NE(unplotted.err.find("dynkern experiment: warning: run3/fig1_ideal.png, fig2_friction_noise.png not written: "
                               "cannot run '/nonexistent/python3'"),
            std::string::npos)
      << unplotted.err;
  EXPECT_EQ(unplotted.out.find("plots:"), std::string::npos);

  const auto bad = testing::run_cli(dir, "experiment --preset huge --out run2");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("preset: expected quick or paper, got 'huge'"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace dynkern
