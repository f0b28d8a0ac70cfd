// dynkern fit --solver sparse-lowrank (with and without --cv) and
// rank-study --solvers sparse-lowrank end to end, against the library's
// fit_model / fit_model_sparse_lowrank_cv on the same data.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "dynkern/io/csv.hpp"
#include "dynkern/model/fit.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/selection/cv.hpp"
#include "support/cli.hpp"

namespace dynkern {
namespace {

using testing::CliResult;
using testing::run_cli;
using testing::TempDir;

Dataset data(Index n, int N, double phase) {
  Dataset d;
  d.dof = N;
  d.X.resize(n, 3 * N);
  for (Index i = 0; i < n; ++i) {
    for (int c = 0; c < 3 * N; ++c) d.X(i, c) = 1.5 * std::sin(phase + 0.61 * static_cast<double>(i) * (c + 1) + c);
  }
  d.tau = (d.X.leftCols(N).array().cos() * d.X.rightCols(N).array()).matrix();
  return d;
}

FitOptions reference_options() {
  FitOptions o;
  JointSpec spec;
  spec.kernel.type = KernelType::Rbfs;
  spec.kernel.sigma = 2.0;
  spec.lambda = 1e-2;
  spec.taper_radius = 1.2;
  o.joints = {spec};
  o.solver = SolverKind::SparseLowRank;
  o.sparse.rank = 40;
  o.sparse.centres.seed = 3;
  return o;
}

TEST(SparseLowRankCli, FitPrintsStatsAndWritesTheLibrarysModel) {
  TempDir dir;
  const Dataset train = data(400, 2, 0.0);
  write_dataset_csv(dir.file("train.csv"), train);
  const Dataset test = data(30, 2, 1.0);
  const CliResult fit = run_cli(dir, "fit --data train.csv --kernel rbfs --sigma 2 --lambda 1e-2 --model m.dkm "
                                     "--solver sparse-lowrank --rank 40 --taper-radius 1.2 --seed 3");
  ASSERT_EQ(fit.code, 0) << fit.err;
  for (const char* s : {"sparse + low-rank KRR", "nnz(S) = ", "nnz(L) = ", "fill", "CHOLMOD peak", "factorization ",
                        "neighbours "}) {
    EXPECT_NE(fit.out.find(s), std::string::npos) << s << "\n" << fit.out;
  }
  const FitResult ref = fit_model(train, reference_options());
  ASSERT_EQ(ref.status, Status::Successful) << ref.message;
  ASSERT_EQ(ref.parts.size(), 1u);
  const SparseLowRankStats& stats = std::get<SparseLowRankSummary>(ref.parts[0].details).stats;
  EXPECT_NE(fit.out.find("nnz(S) = " + std::to_string(stats.nnz) + " "), std::string::npos) << fit.out;
  const Model back = load_model(dir.file("m.dkm"));
  EXPECT_EQ(back.solver, "sparse-lowrank");
  EXPECT_EQ(back.predict(test.X), ref.model.predict(test.X));

  // predict reads the model like any other.
  write_dataset_csv(dir.file("test.csv"), test);
  const CliResult pred = run_cli(dir, "predict --model m.dkm --data test.csv --out pred.csv");
  ASSERT_EQ(pred.code, 0) << pred.err;
  EXPECT_TRUE(std::filesystem::exists(dir.file("pred.csv")));
}

TEST(SparseLowRankCli, CrossValidationOverARadiusGrid) {
  TempDir dir;
  const Dataset train = data(300, 2, 0.0);
  write_dataset_csv(dir.file("train.csv"), train);
  const CliResult fit =
      run_cli(dir, "fit --data train.csv --kernel rbfs --model m.dkm --solver sparse-lowrank --rank 30 --cv 3 "
                   "--sigma-grid 1,4 --lambda-grid 1e-3,1e-1 --taper-radius-grid 0.6,1.5 --seed 2");
  ASSERT_EQ(fit.code, 0) << fit.err;
  EXPECT_NE(fit.out.find("taper_radius"), std::string::npos) << fit.out;
  EXPECT_NE(fit.out.find("8 candidates, 3 folds"), std::string::npos) << fit.out;
  CvOptions cv;  // the split: auto, as fit's default --cv-split
  cv.kernel = KernelType::Rbfs;
  cv.grid.sigma = {1.0, 4.0};
  cv.grid.lambda = {1e-3, 1e-1};
  cv.grid.taper_radius = {0.6, 1.5};
  cv.folds = 3;
  cv.seed = 2;
  FitOptions o = reference_options();
  o.joints.clear();
  o.sparse.rank = 30;
  o.sparse.centres.seed = 2;
  o.scale_inputs = true;  // fit --cv scales the inputs unless --raw (docs/guide.md)
  const FitResult ref = fit_model_cv(train, cv, o);
  ASSERT_EQ(ref.status, Status::Successful) << ref.message;
  const Dataset test = data(20, 2, 2.0);
  EXPECT_EQ(load_model(dir.file("m.dkm")).predict(test.X), ref.model.predict(test.X));
}

TEST(SparseLowRankCli, BadOptions) {
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), data(50, 1, 0.0));
  const std::string base = "fit --data train.csv --kernel rbfs --lambda 1e-3 --model m.dkm ";
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--solver sparse-lowrank --rank 10", "--taper-radius"},
           {"--solver sparse-lowrank --rank 10 --taper-radius -1", "--taper-radius"},
           {"--solver sparse-lowrank --rank 10 --taper-radius 1 --taper-smoothness 3", "--taper-smoothness"},
           {"--solver sparse-lowrank --rank 10 --taper-radius-grid 1,2", "--cv"},
           {"--solver sparse-lowrank --rank 51 --taper-radius 1", "rank"},
           {"--solver nystrom --rank 10 --taper-radius 1", "--solver sparse-lowrank"},
           {"--solver sparse-lowrank --rank 10 --taper-radius 1 --sparse-factorization dense", "factorization"},
       }) {
    const CliResult r = run_cli(dir, base + args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("m.dkm"))) << args;
  }
  // A factor above the limit is a clean failure, no model file.
  const CliResult big = run_cli(dir, base + "--solver sparse-lowrank --rank 10 --taper-radius 100 --max-factor-mib 0.001");
  EXPECT_NE(big.code, 0);
  EXPECT_NE(big.err.find("taper radius"), std::string::npos) << big.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("m.dkm")));
}

TEST(SparseLowRankCli, RankStudyHasOneRowPerRadiusAndRank) {
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), data(400, 2, 0.0));
  write_dataset_csv(dir.file("test.csv"), data(80, 2, 1.0));
  const CliResult r = run_cli(dir,
                              "rank-study --data train.csv --test test.csv --kernel rbfs --sigma 2 --lambda 1e-2 "
                              "--ranks 10,40 --solvers nystrom,sparse-lowrank --centres uniform --taper-radius 0.8,1.6 "
                              "--exact-max 0 --out study");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(testing::read_text(dir.file("study/rank_study.csv")));
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    ASSERT_EQ(f.size(), 10u) << line;
    rows.push_back(f);
  }
  ASSERT_EQ(rows.size(), 2u + 2u * 2u);  // nystrom × 2 ranks + sparse × 2 radii × 2 ranks
  for (const auto& f : rows) {
    if (f[0] != "sparse-lowrank") {
      EXPECT_EQ(f[9], "");
      continue;
    }
    EXPECT_TRUE(f[9] == "0.8" || f[9] == "1.6") << f[9];
    const double kernel_error = std::stod(f[5]);
    EXPECT_GE(kernel_error, 0.0);
    EXPECT_LT(kernel_error, 1.0);
  }
  // At equal rank, the tapered residual reduces the kernel error of Nyström.
  double ny10 = 0, sp10 = 0;
  for (const auto& f : rows) {
    if (f[2] != "10") continue;
    if (f[0] == "nystrom") ny10 = std::stod(f[5]);
    if (f[0] == "sparse-lowrank" && f[9] == "1.6") sp10 = std::stod(f[5]);
  }
  EXPECT_LT(sp10, ny10);
  const CliResult bad = run_cli(dir, "rank-study --data train.csv --test test.csv --kernel rbfs --lambda 1e-3 "
                                     "--ranks 10 --solvers sparse-lowrank --out s2");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--taper-radius"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace dynkern
