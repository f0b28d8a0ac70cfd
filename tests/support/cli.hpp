#pragma once
// Runs the dynkern command-line tool (path from the DYNKERN_CLI environment
// variable, set by ctest) and captures its exit code and output.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynkern/core/types.hpp"

#include "support/temp_dir.hpp"

namespace dynkern::testing {

struct CliResult {
  int code = -1;
  std::string out;
  std::string err;
};

inline std::string cli_path() {
  const char* p = std::getenv("DYNKERN_CLI");
  if (p == nullptr || *p == '\0') throw std::runtime_error("DYNKERN_CLI is not set (run the tests through ctest)");
  return p;
}

/// Runs `<launcher> dynkern <args>` in a shell inside `dir` (shell words;
/// `launcher` e.g. "mpiexec -n 2", or empty).
inline CliResult run_cli_with(const TempDir& dir, const std::string& launcher, const std::string& args) {
  const std::string out = dir.file(".stdout");
  const std::string err = dir.file(".stderr");
  const std::string command = "cd '" + dir.path().string() + "' && " + launcher + " '" + cli_path() + "' " + args +
                              " > '" + out + "' 2> '" + err + "'";
  const int status = std::system(command.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

/// Runs `dynkern <args>` in a shell inside `dir` (args are shell words).
inline CliResult run_cli(const TempDir& dir, const std::string& args) { return run_cli_with(dir, "", args); }

/// Runs a command that must fail: non-zero exit, one line on stderr
/// containing `message`, no file `output` and no temporary file left in `dir`.
inline void expect_failure(const TempDir& dir, const std::string& args, const std::string& output,
                           const std::string& message) {
  const CliResult r = run_cli(dir, args);
  EXPECT_NE(r.code, 0) << args;
  EXPECT_NE(r.err.find(message), std::string::npos) << args << "\nstderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file(output))) << args;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << "left behind: " << entry.path();
  }
}

/// The predictions CSV of `dynkern predict` (header tau1..tauN), n × N.
inline Matrix read_predictions(const std::string& path, int N) {
  std::istringstream in(read_text(path));
  std::string line;
  std::getline(in, line);
  std::string expected;
  for (int j = 1; j <= N; ++j) expected += (j > 1 ? "," : "") + std::string("tau") + std::to_string(j);
  EXPECT_EQ(line, expected);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::size_t pos = 0;
    while (pos <= line.size()) {
      const std::size_t comma = std::min(line.find(',', pos), line.size());
      double v = 0;
      std::from_chars(line.data() + pos, line.data() + comma, v);
      row.push_back(v);
      pos = comma + 1;
    }
    rows.push_back(row);
  }
  Matrix m(static_cast<Index>(rows.size()), N);
  for (Index i = 0; i < m.rows(); ++i) {
    EXPECT_EQ(rows[static_cast<std::size_t>(i)].size(), static_cast<std::size_t>(N));
    for (int j = 0; j < N; ++j) m(i, j) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  }
  return m;
}

}  // namespace dynkern::testing
