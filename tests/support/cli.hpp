#pragma once
// Runs the dynkern command-line tool (path from the DYNKERN_CLI environment
// variable, set by ctest) and captures its exit code and output.

#include <sys/wait.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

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

}  // namespace dynkern::testing
