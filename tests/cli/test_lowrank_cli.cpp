// dynkern fit --solver nystrom|rff and dynkern rank-study end to end.
#include <gtest/gtest.h>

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
using testing::run_cli;
using testing::TempDir;
using testing::wave_dataset;

TEST(LowrankCli, FitWritesTheLibrarysModel) {
  TempDir dir;
  const Dataset train = wave_dataset(400, 2, 0.0);
  write_dataset_csv(dir.file("train.csv"), train);
  const Dataset test = wave_dataset(30, 2, 1.0);
  struct Case {
    std::string args;
    SolverKind solver;
    CentreSelection centres;
  };
  for (const Case& c : {Case{"--solver nystrom --rank 60 --centres pivoted", SolverKind::Nystrom, CentreSelection::Pivoted},
                        Case{"--solver nystrom --rank 60 --centres leverage --seed 4", SolverKind::Nystrom,
                             CentreSelection::Leverage},
                        Case{"--solver rff --rank 80 --seed 4", SolverKind::RandomFeatures, CentreSelection::Uniform}}) {
    const CliResult fit = run_cli(dir, "fit --data train.csv --kernel rbfs --sigma 2 --lambda 1e-3 --model m.dkm " + c.args);
    ASSERT_EQ(fit.code, 0) << fit.err;
    EXPECT_NE(fit.out.find(c.solver == SolverKind::Nystrom ? "jitter" : "random features"), std::string::npos) << fit.out;
    FitOptions o;
    JointSpec spec;
    spec.kernel.type = KernelType::Rbfs;
    spec.kernel.sigma = 2.0;
    spec.lambda = 1e-3;
    o.joints = {spec};
    o.solver = c.solver;
    o.nystrom.rank = 60;
    o.nystrom.centres.method = c.centres;
    o.nystrom.centres.seed = c.args.find("--seed 4") != std::string::npos ? 4 : 0;
    o.features.features = 80;
    o.features.seed = 4;
    const FitResult ref = fit_model(train, o);
    ASSERT_EQ(ref.status, Status::Successful);
    EXPECT_EQ(load_model(dir.file("m.dkm")).predict(test.X), ref.model.predict(test.X)) << c.args;
  }
}

TEST(LowrankCli, BadSolverOptions) {
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), wave_dataset(50, 1, 0.0));
  const std::string base = "fit --data train.csv --kernel rbf --lambda 1e-3 --model m.dkm ";
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--solver svd", "solver"},
           {"--solver rff --rank 7", "--rank"},
           {"--solver nystrom --rank 0", "--rank"},
           {"--solver nystrom --rank 51", "rank"},
           {"--solver nystrom --centres random", "centres"},
       }) {
    const CliResult r = run_cli(dir, base + args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("m.dkm"))) << args;
  }
}

TEST(LowrankCli, RankStudyWritesOneRowPerConfiguration) {
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), wave_dataset(600, 2, 0.0));
  write_dataset_csv(dir.file("test.csv"), wave_dataset(100, 2, 1.0));
  const CliResult r = run_cli(dir,
                              "rank-study --data train.csv --test test.csv --kernel rbfs --sigma 2 --lambda 1e-3 "
                              "--ranks 10,40,160 --solvers nystrom,rff --centres uniform,pivoted --repeats 2 --out study");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(testing::read_text(dir.file("study/rank_study.csv")));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "solver,centres,rank,repeat,test_rms,kernel_rel_error,fit_seconds,predict_us_per_sample,peak_rss_kib,"
            "taper_radius");
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (!line.empty() && line.back() == ',') f.emplace_back();  // the empty taper_radius of these solvers
    ASSERT_EQ(f.size(), 10u) << line;
    rows.push_back(f);
  }
  ASSERT_EQ(rows.size(), 1u + (2 + 1) * 3 * 2);  // exact + (2 centre rules + rff) × 3 ranks × 2 repeats
  EXPECT_TRUE(std::filesystem::exists(dir.file("study/rank_study.png")));
  EXPECT_NE(r.out.find("plot written to"), std::string::npos);
  EXPECT_EQ(rows[0][0], "exact");
  EXPECT_EQ(rows[0][2], "600");
  EXPECT_EQ(std::stod(rows[0][5]), 0.0);
  std::vector<double> pivoted;
  for (const auto& f : rows) {
    EXPECT_GT(std::stol(f[8]), 1000) << "peak_rss_kib";
    EXPECT_GT(std::stod(f[4]), 0.0);
    if (f[0] == "nystrom" && f[1] == "pivoted" && f[3] == "0") pivoted.push_back(std::stod(f[5]));
  }
  ASSERT_EQ(pivoted.size(), 3u);
  EXPECT_GT(pivoted[0], pivoted[1]);
  EXPECT_GT(pivoted[1], pivoted[2]);
  const CliResult bad = run_cli(dir, "rank-study --data train.csv --test test.csv --kernel rbfs --lambda 1e-3 "
                                     "--ranks 10,700 --out s2");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--ranks"), std::string::npos) << bad.err;
}

TEST(LowrankCli, RankStudyWithoutAPlotterWarnsAndKeepsItsTable) {
  // docs/guide.md "Plots and child processes": a plot that cannot be made is
  // a one-line warning, the data file is written, the exit code is 0.
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), wave_dataset(120, 2, 0.0));
  write_dataset_csv(dir.file("test.csv"), wave_dataset(30, 2, 1.0));
  const std::string study = "rank-study --data train.csv --test test.csv --kernel rbfs --sigma 2 --lambda 1e-3 "
                            "--ranks 10 --solvers nystrom --exact-max 0 ";
  const CliResult r = run_cli(dir, study + "--python /nonexistent/python3 --out a");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.file("a/rank_study.csv")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("a/rank_study.png")));
  EXPECT_NE(r.err.find("dynkern rank-study: warning: a/rank_study.png not written: cannot run '/nonexistent/python3'"),
            std::string::npos)
      << r.err;
  const CliResult quiet = run_cli(dir, study + "--no-plots --out b");
  ASSERT_EQ(quiet.code, 0) << quiet.err;
  EXPECT_TRUE(std::filesystem::exists(dir.file("b/rank_study.csv")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("b/rank_study.png")));
  EXPECT_EQ(quiet.err.find("warning"), std::string::npos) << quiet.err;
}

}  // namespace
}  // namespace dynkern
