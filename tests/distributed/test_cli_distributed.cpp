// `mpiexec -n P dynkern convert|predict` against the same commands on one
// process, and the error every rank must exit with.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "dynkern/io/csv.hpp"
#include "support/cli.hpp"
#include "support/random_data.hpp"

namespace dynkern {
namespace {

using testing::CliResult;
using testing::read_text;
using testing::run_cli;
using testing::TempDir;

// `mpiexec -n np dynkern <args>` (oversubscribed: more ranks than cores is fine).
CliResult run_mpi(const TempDir& dir, int np, const std::string& args) {
  return testing::run_cli_with(dir, DYNKERN_MPIEXEC " -n " + std::to_string(np) + " --oversubscribe", args);
}

// Lines of a text that contain `what`.
int count_lines_with(const std::string& text, const std::string& what) {
  std::istringstream in(text);
  int count = 0;
  for (std::string line; std::getline(in, line);) count += line.find(what) != std::string::npos ? 1 : 0;
  return count;
}

// A CSV of numbers under a header (a predictions file), or the numeric
// columns from `skip` on of a metrics file.
Matrix read_matrix(const std::string& path, std::size_t skip = 0) {
  std::istringstream in(read_text(path));
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::istringstream fields(line);
    std::size_t column = 0;
    for (std::string f; std::getline(fields, f, ','); ++column) {
      if (column >= skip) r.push_back(std::stod(f));
    }
    rows.push_back(r);
  }
  Matrix m(static_cast<Index>(rows.size()), rows.empty() ? 0 : static_cast<Index>(rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < rows[i].size(); ++j) m(static_cast<Index>(i), static_cast<Index>(j)) = rows[i][j];
  }
  return m;
}

TEST(DistributedCli, ConvertToHdf5AndBackGivesTheSameCsvAtAnyProcessCount) {
  TempDir dir;
  write_dataset_csv(dir.file("d.csv"), testing::random_dataset(53, 3, 2));
  const CliResult to_h5 = run_mpi(dir, 3, "convert --data d.csv --out d.h5");
  ASSERT_EQ(to_h5.code, 0) << to_h5.err;
  EXPECT_NE(to_h5.out.find("convert: 53 samples, N = 3, with tau"), std::string::npos) << to_h5.out;
  EXPECT_EQ(count_lines_with(to_h5.out, "convert:"), 1) << "only rank 0 prints";
  const CliResult back = run_mpi(dir, 2, "convert --data d.h5 --out back.csv");
  ASSERT_EQ(back.code, 0) << back.err;
  EXPECT_EQ(read_text(dir.file("back.csv")), read_text(dir.file("d.csv")));
  const CliResult serial = run_cli(dir, "convert --data d.h5 --out serial.csv");  // no mpirun
  ASSERT_EQ(serial.code, 0) << serial.err;
  EXPECT_EQ(read_text(dir.file("serial.csv")), read_text(dir.file("d.csv")));
}

TEST(DistributedCli, ABadRowOnTheLastRankEndsEveryRankWithItsMessageAndNoOutput) {
  TempDir dir;
  write_dataset_csv(dir.file("good.csv"), testing::random_dataset(40, 2, 5));
  std::string text = read_text(dir.file("good.csv"));
  const std::size_t last = text.rfind('\n', text.size() - 2) + 1;
  text.replace(last, text.find(',', last) - last, "abc");  // line 41, column q1
  testing::write_text(dir.file("bad.csv"), text);
  const CliResult serial = run_cli(dir, "convert --data bad.csv --out serial.h5");
  ASSERT_NE(serial.code, 0);
  const std::string message = "dynkern convert: error: bad.csv:41: column 'q1': not a number ('abc')";
  EXPECT_EQ(serial.err, message + "\n");
  const CliResult r = run_mpi(dir, 3, "convert --data bad.csv --out out.h5");
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(count_lines_with(r.err, message), 1) << r.err;  // printed once, by rank 0
  EXPECT_EQ(r.err.substr(0, message.size() + 1), message + "\n") << r.err;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename().string().find("out.h5"), std::string::npos) << "left behind: " << entry.path();
  }
}

TEST(DistributedCli, PredictOverRanksMatchesOneProcess) {
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), testing::random_dataset(200, 2, 8));
  write_dataset_csv(dir.file("test.csv"), testing::random_dataset(77, 2, 9));
  ASSERT_EQ(run_cli(dir, "fit --data train.csv --kernel rbfs --sigma 2 --lambda 1e-2 --model m.dkm").code, 0);
  ASSERT_EQ(run_cli(dir, "convert --data test.csv --out test.h5").code, 0);
  const CliResult serial = run_cli(dir, "predict --model m.dkm --data test.csv --out p1.csv --metrics-out m1.csv");
  ASSERT_EQ(serial.code, 0) << serial.err;
  // One rank under mpiexec: the single-process path, byte for byte.
  const CliResult one = run_mpi(dir, 1, "predict --model m.dkm --data test.csv --out pm.csv --metrics-out mm.csv");
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(read_text(dir.file("pm.csv")), read_text(dir.file("p1.csv")));
  EXPECT_EQ(read_text(dir.file("mm.csv")), read_text(dir.file("m1.csv")));
  // Three ranks, CSV and HDF5 input: each row's prediction may differ in the
  // last bits (a row's kernel products are grouped by its block), the errors
  // by the order of their sums.
  for (const std::string input : {"test.csv", "test.h5"}) {
    const CliResult r = run_mpi(dir, 3, "predict --model m.dkm --data " + input + " --out p3.csv --metrics-out m3.csv");
    ASSERT_EQ(r.code, 0) << r.err;
    const Matrix p3 = read_matrix(dir.file("p3.csv"));
    const Matrix p1 = read_matrix(dir.file("p1.csv"));
    ASSERT_EQ(p3.rows(), 77);
    EXPECT_LE((p3 - p1).norm() / p1.norm(), 1e-12) << input;
    EXPECT_EQ(count_lines_with(r.out, "predict: 77 samples"), 1);
    // subset,joint,n,mse,nmse,rms,pe: the same rows, the numbers within rounding.
    const Matrix m3 = read_matrix(dir.file("m3.csv"), 2);
    const Matrix m1 = read_matrix(dir.file("m1.csv"), 2);
    ASSERT_EQ(m3.rows(), m1.rows());
    EXPECT_LE((m3 - m1).norm() / m1.norm(), 1e-10) << input;
  }
}

TEST(DistributedCli, FitOverRanksPredictsLikeTheSingleProcessModel) {
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), testing::random_dataset(180, 2, 8));
  write_dataset_csv(dir.file("test.csv"), testing::random_dataset(40, 2, 9));
  ASSERT_EQ(run_cli(dir, "convert --data train.csv --out train.h5").code, 0);
  const std::string rbfs = "--kernel rbfs --sigma 2 --lambda 1e-2";
  for (const std::string& flags : {"--solver nystrom --rank 50 --centres pivoted " + rbfs, "--solver rff --rank 60 " + rbfs,
                                  "--solver exact " + rbfs,
                                  std::string("--solver nystrom --rank 40 --kernel rbfs --cv 3 --lambda-grid 1e-2,1e-1")}) {
    const CliResult one = run_cli(dir, "fit --data train.csv " + flags + " --model m1.dkm");
    ASSERT_EQ(one.code, 0) << flags << ": " << one.err;
    const CliResult three = run_mpi(dir, 3, "fit --data train.h5 " + flags + " --model m3.dkm");
    ASSERT_EQ(three.code, 0) << flags << ": " << three.err;
    EXPECT_EQ(count_lines_with(three.out, "model written to m3.dkm"), 1);
    EXPECT_NE(three.out.find("processes: 3"), std::string::npos);
    ASSERT_EQ(run_cli(dir, "predict --model m1.dkm --data test.csv --out p1.csv").code, 0);
    ASSERT_EQ(run_cli(dir, "predict --model m3.dkm --data test.csv --out p3.csv").code, 0);
    const Matrix p1 = read_matrix(dir.file("p1.csv"));
    const Matrix p3 = read_matrix(dir.file("p3.csv"));
    ASSERT_EQ(p3.rows(), p1.rows());
    EXPECT_LE((p3 - p1).norm() / p1.norm(), 1e-10) << flags;
  }
  // Sparse + low-rank stays on one process: every rank stops with one message.
  const CliResult sparse = run_mpi(dir, 2, "fit --data train.csv --solver sparse-lowrank --rank 20 --taper-radius 1 " +
                                               rbfs + " --model s.dkm");
  EXPECT_NE(sparse.code, 0);
  EXPECT_EQ(count_lines_with(sparse.err, "sparse-lowrank solver runs on one process"), 1) << sparse.err;
}

// results.csv without its two timing columns (the last two).
std::string without_timings(const std::string& csv) {
  std::istringstream in(csv);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    for (int k = 0; k < 2; ++k) line = line.substr(0, line.rfind(','));
    out += line + "\n";
  }
  return out;
}

TEST(DistributedCli, ExperimentOverRanksWritesTheSameRows) {
  TempDir dir;
  const std::string config = "experiment --dof 1,2 --robots 2 --train 80 --test 40 --kernels pol,rbfs --conditions ideal "
                             "--variants paper --no-plots --out ";
  const CliResult one = run_cli(dir, config + "e1");
  ASSERT_EQ(one.code, 0) << one.err;
  const CliResult three = run_mpi(dir, 3, config + "e3");  // 4 (N, robot) groups on 3 ranks
  ASSERT_EQ(three.code, 0) << three.err;
  const std::string rows1 = read_text(dir.file("e1/results.csv"));
  EXPECT_EQ(std::count(rows1.begin(), rows1.end(), '\n'), 1 + 4 * 2);  // header + groups x kernels
  EXPECT_EQ(without_timings(read_text(dir.file("e3/results.csv"))), without_timings(rows1));
  EXPECT_TRUE(std::filesystem::exists(dir.file("e3/summary.md")));
}

// rank_study.csv's solver,centres,rank,repeat,test_rms,kernel_rel_error (the
// timing and memory columns dropped).
std::string study_results(const std::string& csv) {
  std::istringstream in(csv);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string f;
    for (int k = 0; k < 6 && std::getline(fields, f, ','); ++k) out += f + (k < 5 ? "," : "\n");
  }
  return out;
}

TEST(DistributedCli, RankStudyOverRanksWritesTheSameRows) {
  TempDir dir;
  write_dataset_csv(dir.file("train.csv"), testing::random_dataset(120, 2, 8));
  write_dataset_csv(dir.file("test.csv"), testing::random_dataset(30, 2, 9));
  const std::string args = "rank-study --data train.csv --test test.csv --kernel rbfs --sigma 2 --lambda 1e-2 "
                           "--ranks 10,20 --solvers nystrom,rff --centres uniform,pivoted --repeats 1 --out ";
  const CliResult one = run_cli(dir, args + "s1");
  ASSERT_EQ(one.code, 0) << one.err;
  const CliResult three = run_mpi(dir, 3, args + "s3");  // 7 configurations (exact included) on 3 ranks
  ASSERT_EQ(three.code, 0) << three.err;
  const std::string rows1 = study_results(read_text(dir.file("s1/rank_study.csv")));
  EXPECT_EQ(std::count(rows1.begin(), rows1.end(), '\n'), 1 + 7);
  EXPECT_EQ(study_results(read_text(dir.file("s3/rank_study.csv"))), rows1);
}

TEST(DistributedCli, CommandsThatRunOnOneProcessRefuseSeveralWithOneMessage) {
  TempDir dir;
  const CliResult r = run_mpi(dir, 2, "simulate --dof 2 --samples 10 --out s.csv");
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(count_lines_with(r.err, "dynkern simulate: error: runs on one process"), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("s.csv")));
}

}  // namespace
}  // namespace dynkern
