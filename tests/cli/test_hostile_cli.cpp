// The hostile-input suite (issue 18): the command-line tool run as a hostile
// user would, one table row per case. Each row runs in a fresh directory
// holding small fixtures and checks, independently of the tool's own code:
// the exit status, the key words of the message (one line on stderr when
// the command fails), the files that must not exist afterwards, that no
// temporary file (*.tmp.*) is left, and that every file present before the
// command — inputs above all — is unchanged byte for byte (FNV-1a checksum),
// except the outputs a successful row names. Successful rows also check that
// no "nan" or "inf" reached standard output or an output file.
//
// To add a case, add a row to the table of its family. A row with `pending`
// set documents a change not made yet (the fit and rank-study commands call
// CommandFiles after the lead's refactor); it is skipped with that note and
// passes once the change is made — remove the note then.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "dynkern/io/csv.hpp"
#include "support/cli.hpp"
#include "support/devices.hpp"

namespace fs = std::filesystem;

namespace dynkern {
namespace {

using testing::read_text;
using testing::TempDir;
using testing::write_text;

// ---- fixtures: made once by the tool itself, copied into every case -------
//
// ctest runs every row in its own process: the fixtures are made once per
// build of the tool and kept in the test's working directory (the build
// tree), named by the tool's path and time stamp. A process makes them in a
// private directory and renames it into place; when another was faster, it
// uses that one.

void run_in(const fs::path& dir, const std::string& command) {
  const std::string line = "cd '" + dir.string() + "' && DK='" + testing::cli_path() + "' sh -c '" + command +
                           "' > /dev/null 2>&1";
  if (std::system(line.c_str()) != 0) throw std::runtime_error("fixture command failed: " + command);
}

fs::path make_fixtures() {
  const std::string cli = testing::cli_path();
  const std::string stamp = cli + " " + std::to_string(fs::last_write_time(cli).time_since_epoch().count());
  const fs::path dir = fs::current_path() / ("hostile-fixtures-" + std::to_string(std::hash<std::string>{}(stamp)));
  if (fs::exists(dir / "notau.csv")) return dir;
  const fs::path work = dir.string() + ".building-" + std::to_string(::getpid());
  fs::create_directories(work);
  run_in(work, "$DK simulate --dof 2 --robot-seed 1 --seed 2 --samples 40 --out train.csv --robot-out robot.json");
  run_in(work, "$DK simulate --robot robot.json --seed 3 --samples 30 --out test.csv");
  run_in(work, "$DK fit --data train.csv --kernel rbfs --sigma 2 --lambda 1e-3 --model model.dkm");
  Dataset d = read_dataset_csv((work / "test.csv").string());
  d.tau.resize(0, 0);
  write_dataset_csv((work / "notau.csv").string(), d);  // written last: its presence marks the set complete
  std::error_code ec;
  fs::rename(work, dir, ec);
  if (ec) fs::remove_all(work);  // another process was first
  return dir;
}

const fs::path& fixtures() {
  static const fs::path dir = make_fixtures();
  return dir;
}

// ---- one case ---------------------------------------------------------------

struct Case {
  std::string name;
  std::string command;  // sh script run in the case directory; $DK is the tool
  int code = 1;         // expected exit status (128 + n for signal n, 124: hung)
  std::vector<std::string> words = {};   // in stderr (failure) or stdout + stderr (success)
  std::vector<std::string> absent = {};  // files that must not exist afterwards
  std::vector<std::string> changes = {}; // files the command may write (successful rows)
  std::function<void(const TempDir&)> setup = {};
  std::function<void(const TempDir&, const std::string& out)> check = {};  // extra checks of a successful row
  std::string pending = {};  // non-empty: skipped, with this note (a change not made yet)
};

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// Regular files under `dir` (not through links, not dot files) → checksum.
std::map<std::string, std::uint64_t> snapshot(const TempDir& dir) {
  std::map<std::string, std::uint64_t> files;
  for (const auto& e : fs::recursive_directory_iterator(dir.path())) {
    const std::string rel = fs::relative(e.path(), dir.path()).string();
    if (rel.front() == '.' || e.is_symlink() || !e.is_regular_file()) continue;
    files[rel] = fnv1a(read_text(e.path().string()));
  }
  return files;
}

std::vector<std::string> temporaries(const TempDir& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir.path())) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(e.path().string());
  }
  return found;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// A non-finite number as dynkern or printf would spell it.
bool has_non_finite(const std::string& text) {
  const std::string t = lower(text);
  for (const char* word : {"nan", "inf"}) {
    for (std::size_t p = t.find(word); p != std::string::npos; p = t.find(word, p + 1)) {
      const bool left = p == 0 || !std::isalpha(static_cast<unsigned char>(t[p - 1]));
      const bool right = p + 3 >= t.size() || !std::isalpha(static_cast<unsigned char>(t[p + 3])) ||
                         t.compare(p, 8, "infinity") == 0;
      if (left && right) return true;
    }
  }
  return false;
}

void run_case(const Case& c) {
  if (!c.pending.empty()) GTEST_SKIP() << "pending: " << c.pending;
  TempDir dir;
  for (const auto& e : fs::directory_iterator(fixtures())) {
    if (e.is_regular_file()) fs::copy_file(e.path(), dir.path() / e.path().filename());
  }
  if (c.setup) c.setup(dir);
  write_text(dir.file(".case.sh"), c.command + "\n");
  const auto before = snapshot(dir);
  const std::string line = "cd '" + dir.path().string() + "' && DK='" + testing::cli_path() +
                           "' timeout -k 5 60 sh .case.sh > .stdout 2> .stderr";
  const int status = std::system(line.c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  const std::string out = read_text(dir.file(".stdout"));
  const std::string err = read_text(dir.file(".stderr"));
  SCOPED_TRACE("command: " + c.command + "\nstdout: " + out.substr(0, 2000) + "\nstderr: " + err.substr(0, 2000));

  EXPECT_EQ(code, c.code);
  const std::string said = c.code == 0 ? out + err : err;
  for (const std::string& w : c.words) EXPECT_NE(said.find(w), std::string::npos) << "missing: " << w;
  if (c.code != 0 && c.code < 128) {
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << "one line on stderr";
    EXPECT_EQ(err.rfind("dynkern ", 0), 0u) << "starts with the command";
    EXPECT_LT(err.size(), 1100u) << "long input echoed in full";
  }
  for (const std::string& f : c.absent) EXPECT_FALSE(fs::exists(fs::symlink_status(dir.file(f)))) << f;
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
  const auto after = snapshot(dir);
  for (const auto& [file, sum] : before) {
    if (std::find(c.changes.begin(), c.changes.end(), file) != c.changes.end()) continue;
    const auto it = after.find(file);
    ASSERT_NE(it, after.end()) << file << " was removed";
    EXPECT_EQ(it->second, sum) << file << " was changed";
  }
  if (c.code == 0) {
    EXPECT_FALSE(has_non_finite(out)) << "non-finite number on stdout";
    for (const std::string& f : c.changes) {
      if (fs::is_regular_file(dir.file(f))) {
        EXPECT_FALSE(has_non_finite(read_text(dir.file(f)))) << f;
      }
    }
    if (c.check) c.check(dir, out);
  }
}

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class Hostile : public ::testing::TestWithParam<Case> {};
TEST_P(Hostile, Case) { run_case(GetParam()); }
std::string case_name(const ::testing::TestParamInfo<Case>& info) { return info.param.name; }

// ---- small helpers for the rows ---------------------------------------------

std::string predict_on(const std::string& data, const std::string& rest) {
  return "$DK predict --model model.dkm --data " + data + " " + rest;
}
std::string predict(const std::string& rest) { return predict_on("test.csv", rest); }
const char* kFit = "$DK fit --kernel rbfs --sigma 2 --lambda 1e-3";
std::string fit(const std::string& rest) { return std::string(kFit) + " " + rest; }
std::string simulate(const std::string& rest) { return "$DK simulate --dof 2 --robot-seed 1 --seed 1 " + rest; }
std::string rank_study(const std::string& rest) {
  return "$DK rank-study --data train.csv --test test.csv --kernel rbfs --sigma 2 --lambda 1e-3 --ranks 4 "
         "--solvers nystrom --exact-max 0 " + rest;
}

// A valid 2-link robot file with the given first mass and vertical gravity.
std::string robot_json(const std::string& mass, const std::string& gravity) {
  const std::string body = "\"com\": [0.1, 0, 0], \"inertia\": [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]}";
  return "{\"gravity\": [0, 0, " + gravity + "], \"links\": [{\"a\": 0.3, \"alpha\": 1.5707963267948966, \"d\": 0, "
         "\"mass\": " + mass + ", " + body + ", {\"a\": 0.3, \"alpha\": 0, \"d\": 0, \"mass\": 1, " + body + "]}";
}

// ---- family 1 and 11: an output never destroys an input; a failed command leaves no output

std::vector<Case> aliasing_cases() {
  auto mk_same = [](const TempDir& d) {
    fs::create_directory(d.path() / "same");
    fs::copy_file(d.file("test.csv"), d.file("same/v.csv"));
  };
  return {
      {"PredictOutIsData", predict("--out test.csv"), 1, {"--out 'test.csv' is the same file as --data"}},
      {"PredictOutIsModel", predict("--out model.dkm"), 1, {"--model 'model.dkm'"}},
      {"PredictMetricsIsData", predict("--out p.csv --metrics-out test.csv"), 1, {"--metrics-out 'test.csv'"}, {"p.csv"}},
      {"PredictMetricsIsOut", predict("--out p.csv --metrics-out p.csv"), 1, {"same file as --out"}, {"p.csv"}},
      {"PredictMetricsIsModel", predict("--out p.csv --metrics-out model.dkm"), 1, {"--model"}, {"p.csv"}},
      {"PredictOutIsExcludeRowsOf", predict("--out train.csv --exclude-rows-of train.csv"), 1,
       {"--out 'train.csv' is the same file as --exclude-rows-of 'train.csv'"}},
      {"PredictOutDotSpelling", "$DK predict --model model.dkm --data same/v.csv --out same/./v.csv", 1,
       {"same file as --data"}, {}, {}, mk_same},
      {"PredictOutHardLink", predict("--out hard.csv"), 1, {"--out 'hard.csv' is the same file as --data 'test.csv'"}, {}, {},
       [](const TempDir& d) { fs::create_hard_link(d.file("test.csv"), d.file("hard.csv")); }},
      {"PredictOutSymlinkToData", predict("--out link.csv"), 1, {"same file as --data"}, {}, {},
       [](const TempDir& d) { fs::create_symlink("test.csv", d.file("link.csv")); }},
      {"SimulateOutIsRobot", "$DK simulate --robot robot.json --seed 1 --samples 5 --out robot.json", 1,
       {"--out 'robot.json' is the same file as --robot"}},
      {"SimulateRobotOutIsRobot", "$DK simulate --robot robot.json --seed 1 --samples 5 --out s.csv --robot-out robot.json",
       1, {"--robot-out"}, {"s.csv"}},
      {"SimulateCleanOutIsOut", simulate("--samples 5 --out s.csv --clean-out ./s.csv"), 1, {"--clean-out"}, {"s.csv"}},
      {"IdentifyOutIsData", "$DK identify --data train.csv --robot robot.json --out train.csv", 1,
       {"--out 'train.csv' is the same file as --data"}},
      {"IdentifyUrdfOutIsRobot", "$DK identify --data train.csv --robot robot.json --out p.json --urdf-out ./robot.json", 1,
       {"--urdf-out", "same file as --robot"}, {"p.json"}},
      {"PredictStdOnPhysicsMeanWithoutCovariance",
       "$DK fit --data train.csv --kernel none --mean rbd --robot robot.json --model m.dkm > /dev/null && "
       "$DK predict --model m.dkm --data test.csv --std --out p.csv", 1,
       {"m.dkm: no parameter covariance stored for its physics mean", "--store-variance"}, {"p.csv"}},
      {"FitMeanRobotIsModel", "$DK fit --data train.csv --kernel none --mean rbd --robot robot.json --model robot.json", 1,
       {"--model 'robot.json' is the same file as --robot"}},
      {"PredictBadMetricsDirLeavesNoOut", predict("--out p.csv --metrics-out nodir/m.csv"), 1,
       {"--metrics-out", "does not exist"}, {"p.csv"}},
      {"PredictExcludeRowsOfWithoutTorques", predict("--out p.csv --exclude-rows-of notau.csv"), 1,
       {"no torque columns"}, {"p.csv"}},
      {"PredictExcludeRowsOfMissing", predict("--out p.csv --exclude-rows-of missing.csv"), 1,
       {"--exclude-rows-of", "missing.csv"}, {"p.csv"}},
      {"PredictMetricsWithoutTorques", "$DK predict --model model.dkm --data notau.csv --out p.csv --metrics-out m.csv", 1,
       {"need torque columns"}, {"p.csv", "m.csv"}},
      {"FitModelIsData", "$DK fit --data train.csv --kernel rbfs --lambda 1 --model train.csv", 1,
       {"--model 'train.csv' is the same file as --data"}},
      {"FitModelSymlinkToData", "$DK fit --data train.csv --kernel rbfs --lambda 1 --model link.dkm", 1,
       {"same file as --data"}, {}, {}, [](const TempDir& d) { fs::create_symlink("train.csv", d.file("link.dkm")); }},
      {"RankStudyCsvIsData", "$DK rank-study --data rs/rank_study.csv --test test.csv --kernel rbfs --lambda 1 --ranks 4 "
       "--solvers nystrom --out rs", 1, {"same file as --data"}, {}, {},
       [](const TempDir& d) {
         fs::create_directory(d.path() / "rs");
         fs::copy_file(d.file("train.csv"), d.file("rs/rank_study.csv"));
       }},
      {"RankStudyBadTestReportedOnce",
       "$DK rank-study --data train.csv --test notau.csv --kernel rbfs --lambda 1e-3 --ranks 4 --solvers nystrom --out rs",
       1, {"dynkern rank-study: error: notau.csv:1: no torque columns"}, {"rs"}},
      // 60 random features on 40 distinct samples (each twice) at lambda 0: the worker's fit fails.
      {"RankStudyWorkerFailureIsOneLine",
       "$DK rank-study --data dup.csv --test test.csv --kernel rbfs --sigma 2 --lambda 0 --ranks 60 --solvers rff "
       "--exact-max 0 --out rs",
       1, {"dynkern rank-study: error: configuration rff/none rank 60 failed: "}, {"rs/rank_study.csv"}, {},
       [](const TempDir& d) {
         const std::string text = read_text(d.file("train.csv"));
         write_text(d.file("dup.csv"), text + text.substr(text.find('\n') + 1));
       }},
  };
}

// ---- family 2: symbolic links, devices, standard output ---------------------

std::vector<Case> target_cases() {
  return {
      // `null` and `full` are private copies of /dev/null and /dev/full (support/devices.hpp).
      {"PredictToDevNull", predict("--out null --metrics-out null"), 0, {"predictions written to null"}, {}, {},
       [](const TempDir& d) { testing::private_device(d, "null", 3); },
       [](const TempDir& d, const std::string&) { EXPECT_TRUE(fs::is_character_file(d.file("null"))); }},
      {"PredictThroughDanglingSymlink", predict("--out link.csv"), 0, {}, {}, {"target.csv"},
       [](const TempDir& d) { fs::create_symlink("target.csv", d.file("link.csv")); },
       [](const TempDir& d, const std::string&) {
         EXPECT_TRUE(fs::is_symlink(d.file("link.csv")));
         EXPECT_EQ(read_text(d.file("target.csv")).rfind("tau1,tau2\n", 0), 0u);
       }},
      {"PredictThroughSymlinkReplacesTarget", predict("--out sub/link.csv"), 0, {}, {}, {"old.csv"},
       [](const TempDir& d) {
         fs::create_directory(d.path() / "sub");
         write_text(d.file("old.csv"), "old\n");
         fs::create_symlink("../old.csv", d.file("sub/link.csv"));
       },
       [](const TempDir& d, const std::string&) {
         EXPECT_TRUE(fs::is_symlink(d.file("sub/link.csv")));
         EXPECT_EQ(read_text(d.file("old.csv")).rfind("tau1,tau2\n", 0), 0u);
       }},
      {"PredictToStandardOutput", predict("--out -"), 0, {"predictions written to -"}, {}, {}, {},
       [](const TempDir&, const std::string& out) {
         EXPECT_EQ(out.rfind("tau1,tau2\n", 0), 0u);
         EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 31) << "only the CSV on stdout";
       }},
      {"SimulateToStandardOutput", simulate("--samples 3 --out -"), 0, {}, {}, {}, {},
       [](const TempDir&, const std::string& out) {
         EXPECT_EQ(out.rfind("q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2\n", 0), 0u);
         EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 4);
       }},
      {"PredictToFifo", "mkfifo f && { cat f > got.txt & } && " + predict("--out f") + " && wait", 0, {}, {}, {"got.txt"},
       {}, [](const TempDir& d, const std::string&) {
         const std::string got = read_text(d.file("got.txt"));
         EXPECT_EQ(std::count(got.begin(), got.end(), '\n'), 31);
         EXPECT_TRUE(fs::is_fifo(d.file("f")));
       }},
      {"PredictToDevFull", predict("--out full"), 1, {"cannot write 'full': No space left on device"}, {}, {},
       [](const TempDir& d) { testing::private_device(d, "full", 7); }},
      {"PredictToDirectory", predict("--out sub"), 1, {"--out", "'sub'", "directory"}, {}, {},
       [](const TempDir& d) { fs::create_directory(d.path() / "sub"); }},
      {"PredictToMissingDirectory", predict("--out nodir/p.csv"), 1, {"directory 'nodir' does not exist"}},
      {"SimulateTwoStandardOutputs", simulate("--samples 3 --out - --clean-out /proc/self/fd/1 > o.txt"), 1,
       {"--clean-out '/proc/self/fd/1' is the same file as --out '-'"}},
  };
}

// ---- families 3, 4, 5, 7: nesting, sizes, memory, threads --------------------

std::vector<Case> resource_cases() {
  return {
      {"RobotJsonDeeplyNested", "$DK simulate --robot deep.json --seed 1 --samples 3 --out s.csv", 1,
       {"nested deeper than 64 levels"}, {"s.csv"}, {},
       [](const TempDir& d) { write_text(d.file("deep.json"), std::string(60000, '[') + std::string(60000, ']')); }},
      {"RobotJsonNestedLinks", "$DK simulate --robot deep.json --seed 1 --samples 3 --out s.csv", 1,
       {"nested deeper than 64 levels"}, {"s.csv"}, {},
       [](const TempDir& d) {
         write_text(d.file("deep.json"), "{\"links\":[" + std::string(60000, '[') + std::string(60000, ']') + "]}");
       }},
      {"TrajectoryHarmonicsHuge", simulate("--samples 10 --trajectory --trajectory-harmonics 100000000 --out s.csv"), 1,
       {"--trajectory-harmonics", "[1, 10000]"}, {"s.csv"}},
      {"SamplesHuge", simulate("--samples 1000000000000 --out s.csv"), 1, {"--samples 1000000000000", "needs", "available"},
       {"s.csv"}},
      {"SamplesOverAddressLimit", "ulimit -v 2000000; " + simulate("--samples 100000000 --out s.csv"), 1,
       {"needs", "ulimit -v"}, {"s.csv"}},
      {"RffRankHuge", fit("--data train.csv --solver rff --rank 1000000000 --model f.dkm"), 1,
       {"random features (D = 1000000000) needs", "available"}, {"f.dkm"}},
      {"ExactOverAddressLimit",
       "$DK simulate --dof 1 --robot-seed 1 --seed 1 --samples 3000 --out big.csv && ulimit -v 120000 && " +
           fit("--data big.csv --model f.dkm"),
       1, {"exact KRR on n = 3000 samples", "needs", "ulimit -v"}, {"f.dkm"}, {"big.csv"}},
      {"ExperimentTrainHuge", "$DK experiment --train 1000000000 --out e --no-plots", 1,
       {"experiment --train 1000000000", "needs"}, {"e"}},
      {"ModelIsDevZero", "$DK predict --model /dev/zero --data test.csv --out p.csv", 1,
       {"--model: cannot read '/dev/zero': not a regular file"}, {"p.csv"}},
      {"ModelIsDirectory", "mkdir mdir && $DK predict --model mdir --data test.csv --out p.csv", 1,
       {"--model: cannot read 'mdir': it is a directory"}, {"p.csv"}},
      {"ThreadsOverCap", fit("--data train.csv --threads 2000 --model f.dkm"), 1, {"--threads", "[0, 1024]"}, {"f.dkm"}},
      {"ThreadsOverAddressLimit", "ulimit -s 8192; ulimit -v 2000000; " + fit("--data train.csv --threads 400 --model f.dkm"), 1,
       {"cannot start 400 threads", "stack"}, {"f.dkm"}},
      {"FitEndsUnderTightAddressLimit", "ulimit -v 150000; " + fit("--data train.csv --model f.dkm"), 0,
       {"model written"}, {}, {"f.dkm"}},
      {"LapackUnderTightAddressLimit", "ulimit -v 150000; " + fit("--data train.csv --cholesky lapack --model f.dkm"), 1,
       {"OpenBLAS", "address space", "ulimit -v"}, {"f.dkm"}},
      {"CsvMoreThan1000Joints", predict_on("wide.csv", "--out p.csv"), 1,
       {"wide.csv:1: column 'q1001': at most N = 1000 joints"}, {"p.csv"}, {},
       [](const TempDir& d) {
         std::string header, row;
         for (const char* k : {"q", "qd", "qdd", "tau"}) {
           for (int i = 1; i <= 1001; ++i) {
             header += (header.empty() ? "" : ",") + std::string(k) + std::to_string(i);
             row += row.empty() ? "0" : ",0";
           }
         }
         write_text(d.file("wide.csv"), header + "\n" + row + "\n");
       }},
      {"SimulateMoreThan1000Joints", "$DK simulate --dof 1001 --robot-seed 1 --seed 1 --samples 2 --out s.csv", 1,
       {"--dof: expected an integer in [1, 1000], got 1001"}, {"s.csv"}},
      {"RobotMoreThan1000Links", "$DK simulate --robot many.json --seed 1 --samples 2 --out s.csv", 1,
       {"at most 1000 links"}, {"s.csv"}, {},
       [](const TempDir& d) {
         const std::string link = "{\"a\":0,\"alpha\":0,\"d\":0,\"mass\":1,\"com\":[0,0,0],\"inertia\":[[1,0,0],[0,1,0],[0,0,1]]}";
         std::string links;
         for (int i = 0; i < 1001; ++i) links += (i ? "," : "") + link;
         write_text(d.file("many.json"), "{\"links\":[" + links + "]}");
       }},
  };
}

// ---- family 6: temporary files ----------------------------------------------

std::vector<Case> temporary_cases() {
  return {
      {"FileSizeLimit", "ulimit -f 100; $DK simulate --dof 7 --robot-seed 1 --seed 1 --samples 30000 --out s.csv", 1,
       {"cannot write 's.csv': File too large"}, {"s.csv"}},
      // pid 2^31 - 2 exceeds any pid_max: its process cannot exist.
      {"StaleTemporaryRemoved", simulate("--samples 3 --out s.csv"), 0, {}, {}, {"s.csv", "s.csv.tmp.2147483646.0"},
       [](const TempDir& d) { write_text(d.file("s.csv.tmp.2147483646.0"), "stale"); }},
      {"LiveTemporaryKept", simulate("--samples 3 --out s.csv") + " && test -f s.csv.tmp.1.0 && rm s.csv.tmp.1.0", 0, {}, {},
       {"s.csv", "s.csv.tmp.1.0"}, [](const TempDir& d) { write_text(d.file("s.csv.tmp.1.0"), "pid 1 is alive"); }},
  };
}

// ---- family 8: finite results, or the cause --------------------------------

std::vector<Case> finite_cases() {
  auto torque_1e308 = [](const TempDir& d) {
    std::string text = read_text(d.file("train.csv"));
    const auto line2 = text.find('\n', text.find('\n') + 1);  // end of the first data row
    const auto comma = text.rfind(',', line2);
    text.replace(comma + 1, line2 - comma - 1, "1e308");
    write_text(d.file("huge.csv"), text);
  };
  auto identical_rows = [](const TempDir& d) {
    const std::string text = read_text(d.file("test.csv"));
    const auto header = text.find('\n');
    const auto row = text.substr(header + 1, text.find('\n', header + 1) - header);
    std::string out = text.substr(0, header + 1);
    for (int i = 0; i < 40; ++i) out += row;
    write_text(d.file("same.csv"), out);
  };
  auto zero_joint = [](const TempDir& d) {
    Dataset data = read_dataset_csv(d.file("train.csv"));
    data.tau.col(1).setZero();
    write_dataset_csv(d.file("zero.csv"), data);
  };
  const std::string why = "overflow a double";
  return {
      {"SimulateHugeMass", "$DK simulate --robot r.json --seed 1 --samples 5 --out s.csv", 1, {"not finite", why}, {"s.csv"},
       {}, [](const TempDir& d) { write_text(d.file("r.json"), robot_json("1e308", "-9.81")); }},
      {"SimulateHugeGravity", "$DK simulate --robot r.json --seed 1 --samples 5 --out s.csv", 1, {"not finite", why},
       {"s.csv"}, {}, [](const TempDir& d) { write_text(d.file("r.json"), robot_json("1", "-1e308")); }},
      {"SimulateHugeNoise", simulate("--samples 50 --noise 1e308 --normalize --out s.csv"), 1, {"not finite", why},
       {"s.csv"}},
      {"PredictFromHugeTorqueModel",
       "$DK fit --data huge.csv --kernel rbfs --sigma 2 --lambda 1e-3 --model h.dkm > /dev/null && "
       "$DK predict --model h.dkm --data test.csv --out p.csv",
       1, {"overflows", "too large in magnitude"}, {"p.csv"}, {"h.dkm"}, torque_1e308},
      {"MetricsOfHugeTorque", predict_on("huge.csv", "--out p.csv --metrics-out m.csv"), 1,
       {"MSE of tau", "overflows"}, {"p.csv", "m.csv"}, {}, torque_1e308},
      {"IdenticalRowsHaveNoNmse", predict_on("same.csv", "--out p.csv --metrics-out m.csv"), 0,
       {"n/a (constant target)"}, {}, {"p.csv", "m.csv"}, identical_rows,
       [](const TempDir& d, const std::string& out) {
         EXPECT_EQ(out.find("e+1"), std::string::npos) << "no huge nMSE";
         EXPECT_NE(read_text(d.file("m.csv")).find(",40,"), std::string::npos);
         EXPECT_NE(read_text(d.file("m.csv")).find("all,1,40,"), std::string::npos);
       }},
      {"InvarianceZeroTorqueJoint", "$DK check-invariance --data zero.csv --joint 1", 0, {"n/a (both 0)"}, {}, {},
       zero_joint},
  };
}

// ---- families 9 and 10: clear errors, no flag silently replaced ------------

std::vector<Case> message_cases() {
  auto bad_field = [](const std::string& name, const std::string& field) {
    return [name, field](const TempDir& d) {
      std::string text = read_text(d.file("test.csv"));
      const auto header = text.find('\n');
      text.replace(header + 1, text.find(',', header) - header - 1, field);
      write_text(d.file(name), text);
    };
  };
  const std::string bad = predict_on("bad.csv", "--out p.csv");
  return {
      {"HugeFieldEchoCapped", bad, 1, {"not a number ('xxxxxxxx", "\xE2\x80\xA6')"}, {"p.csv"}, {},
       bad_field("bad.csv", std::string(10'000'000, 'x'))},
      {"NulByteDoesNotCutMessage", bad, 1, {"not a number ('1\\0ab')"}, {"p.csv"}, {},
       bad_field("bad.csv", std::string("1\0ab", 4))},
      {"CsvUnderflow", bad, 1, {"'1e-400' underflows"}, {"p.csv"}, {}, bad_field("bad.csv", "1e-400")},
      {"CsvOverflow", bad, 1, {"'1e400' overflows"}, {"p.csv"}, {}, bad_field("bad.csv", "1e400")},
      {"OptionUnderflow", "$DK fit --data train.csv --kernel rbfs --sigma 1e-400 --lambda 1 --model f.dkm", 2,
       {"--sigma: '1e-400' underflows"},
       {"f.dkm"}},
      {"ListUnderflow", "$DK fit --data train.csv --kernel rbfs --sigma 2 --cv 2 --lambda-grid 1e-400 --model f.dkm", 1,
       {"--lambda-grid: '1e-400' underflows"}, {"f.dkm"}},
      {"LongOptionValueCapped", "$DK experiment --kernels " + std::string(5000, 'k') + " --out e", 1, {"\xE2\x80\xA6"},
       {"e"}},
      {"ExcludeRowsWithoutTorquesSaysWhy", predict("--out p.csv --exclude-rows-of notau.csv"), 1,
       {"--exclude-rows-of notau.csv: no torque columns tau1..tau2 (rows are matched on their inputs and torques)"},
       {"p.csv"}},
      {"FitWithoutTorquesNotNeededToFitWording", fit("--data notau.csv --model f.dkm"), 1,
       {"notau.csv:1: no torque columns tau1..tau2 (this command needs them)"}, {"f.dkm"}},
      {"ExperimentRobotsZero", "$DK experiment --robots 0 --out e --no-plots", 1, {"--robots: expected an integer >= 1, got 0"},
       {"e"}},
      {"ExperimentTrainZero", "$DK experiment --train 0 --out e --no-plots", 1, {"--train: expected"}, {"e"}},
      {"ExperimentTestZero", "$DK experiment --test 0 --out e --no-plots", 1, {"--test: expected an integer >= 1"}, {"e"}},
      {"ExperimentEmptyKernels", "$DK experiment --kernels '' --out e --no-plots", 2, {"--kernels: expected a value, got ''"},
       {"e"}},
      {"ExperimentOutIsFile", "$DK experiment --out test.csv --no-plots --dof 1 --robots 1 --train 4 --test 2", 1,
       {"not a directory"}},
      {"SimulateEmptyRange", simulate("--samples 3 --q-range '' --out s.csv"), 2, {"--q-range: expected a value"}, {"s.csv"}},
      {"SeedMinusOneFit", fit("--data train.csv --seed -1 --model f.dkm"), 2,
       {"--seed: expected an integer in [0, 2^64), got '-1'"}, {"f.dkm"}},
      {"SeedMinusOneSimulate", "$DK simulate --dof 2 --robot-seed 1 --seed -1 --samples 3 --out s.csv", 2,
       {"--seed: expected an integer in [0, 2^64), got '-1'"}, {"s.csv"}},
      {"SeedMinusOneExperiment", "$DK experiment --seed -1 --out e", 2, {"--seed: expected an integer in [0, 2^64)"}, {"e"}},
      {"SeedMinusOneCheckInvariance", "$DK check-invariance --data train.csv --joint 1 --seed -1", 2,
       {"--seed: expected an integer in [0, 2^64)"}},
      {"SeedMinusOneRankStudy", rank_study("--seed -1 --out rs"), 2, {"--seed: expected an integer in [0, 2^64)"}, {"rs"}},
      {"EmptySigmaGrid", "$DK fit --data train.csv --kernel rbfs --cv 2 --sigma-grid '' --model f.dkm", 2,
       {"--sigma-grid: expected a value, got ''"}, {"f.dkm"}},
      {"EmptyLambdaGrid", "$DK fit --data train.csv --kernel rbfs --cv 2 --lambda-grid '' --model f.dkm", 2,
       {"--lambda-grid: expected a value, got ''"}, {"f.dkm"}},
      {"RankStudyDeltaWithRbfs", rank_study("--delta 0.3 --out rs"), 1, {"--delta needs --kernel mkl"}, {"rs"}},
      {"RankStudyTaperRadiusWithoutSparse", rank_study("--taper-radius 1 --out rs"), 1,
       {"--taper-radius needs sparse-lowrank in --solvers"}, {"rs"}},
      {"RobotJsonUnderflow", "$DK simulate --robot r.json --seed 1 --samples 3 --out s.csv", 1,
       {"r.json: '1e-400' underflows"}, {"s.csv"}, {},
       [](const TempDir& d) { write_text(d.file("r.json"), robot_json("1e-400", "-9.81")); }},
      {"DeltaWithPol", "$DK fit --data train.csv --kernel pol --delta 0.3 --lambda 1 --model f.dkm", 1,
       {"--delta and --delta-grid need --kernel mkl"}, {"f.dkm"}},
      {"RankWithExact", fit("--data train.csv --rank 10 --model f.dkm"), 1,
       {"--rank needs --solver nystrom, rff or sparse-lowrank"}, {"f.dkm"}},
      {"TaperRadiusZero", fit("--data train.csv --solver sparse-lowrank --rank 4 --taper-radius 0 --model f.dkm"), 1,
       {"--taper-radius: expected"}, {"f.dkm"}},
  };
}

std::vector<Case> all_cases() {
  std::vector<Case> all;
  for (auto family : {aliasing_cases, target_cases, resource_cases, temporary_cases, finite_cases, message_cases}) {
    for (Case& c : family()) all.push_back(std::move(c));
  }
  return all;
}

INSTANTIATE_TEST_SUITE_P(Cli, Hostile, ::testing::ValuesIn(all_cases()), case_name);

// ---- family 6: signals during a write ----------------------------------------

// Starts `dynkern simulate` writing a 7-joint data set, waits until its
// temporary file exists, sends the signal and checks that the process ended
// by that signal and removed its temporary file (and wrote no output).
void interrupt_write(int sig) {
  TempDir dir;
  const std::string cli = testing::cli_path();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (::chdir(dir.path().c_str()) != 0) ::_exit(127);
    // A child of a test runner may start with signals ignored: restore them.
    for (int s : {SIGINT, SIGTERM, SIGHUP, SIGXFSZ}) ::signal(s, SIG_DFL);
    ::execl(cli.c_str(), cli.c_str(), "simulate", "--dof", "7", "--robot-seed", "1", "--seed", "1", "--samples", "100000",
            "--out", "s.csv", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  bool seen = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!seen && std::chrono::steady_clock::now() < deadline) {
    seen = !temporaries(dir).empty();
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(seen) << "no temporary file appeared";
  if (WIFSIGNALED(status)) {
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_FALSE(fs::exists(dir.file("s.csv")));
  } else {
    ADD_FAILURE() << "the process finished before the signal (exit " << WEXITSTATUS(status) << ")";
  }
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
}

TEST(HostileSignals, InterruptedWriteLeavesNoTemporary) {
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGXFSZ}) {
    SCOPED_TRACE(::strsignal(sig));
    interrupt_write(sig);
  }
}

// ---- family 12: which backends give the same model at any thread count ------

TEST(HostileDeterminism, TiledAndEigenModelsAreBitwiseEqualAt1And2Threads) {
  TempDir dir;
  const std::string cli = testing::cli_path();
  auto run = [&](const std::string& args) {
    const std::string line = "cd '" + dir.path().string() + "' && '" + cli + "' " + args + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(line.c_str()), 0) << args;
  };
  // 600 samples: several tiles and a tiled factorization with parallel tasks.
  run("simulate --dof 2 --robot-seed 1 --seed 4 --samples 600 --out d.csv");
  for (const char* backend : {"tiled", "eigen"}) {
    for (int t : {1, 2}) {
      run(std::string("fit --data d.csv --kernel rbfs --sigma 2 --lambda 1e-6 --cholesky ") + backend + " --threads " +
          std::to_string(t) + " --model " + backend + std::to_string(t) + ".dkm");
    }
    EXPECT_EQ(read_text(dir.file(std::string(backend) + "1.dkm")), read_text(dir.file(std::string(backend) + "2.dkm")))
        << backend;
  }
}

}  // namespace
}  // namespace dynkern
