#pragma once
// Child processes of the dynkern tool — rank-study's per-configuration
// workers and the embedded plotting scripts — with one failure policy
// (docs/guide.md, "Plots and child processes"):
//
// - A worker that fails (cannot be started, exits non-zero, is killed by a
//   signal) is an error: `run_self` throws std::runtime_error saying which
//   and carrying the worker's own one-line message (or how it ended). The
//   command stops with the usual one-line error and exit code 1, before
//   writing its result file.
// - A plot that cannot be made (python3 missing, matplotlib missing, the
//   script failing) is a warning: a command writes its data files before it
//   plots, so `run_plot` prints one line
//   "dynkern <command>: warning: <outputs> not written: <reason>" on stderr
//   and returns false, and the command exits 0. `--no-plots` skips plotting.

#include <string>
#include <vector>

namespace dynkern::cli {

/// How a child process ended.
struct ChildExit {
  std::string start_error;  ///< why it could not be started (exec's error), else empty
  int exit_code = -1;       ///< its exit code, -1 when it did not exit normally
  int signal = 0;           ///< the signal that killed it, else 0
  std::string output;       ///< what it wrote on the captured stream(s)
  long peak_rss_kib = 0;    ///< its peak resident set size (wait4's ru_maxrss), KiB

  bool succeeded() const { return start_error.empty() && exit_code == 0; }
  /// "exit code 3", "killed by signal 9 (Killed)" or "cannot run 'x': …".
  std::string describe(const std::string& program) const;
};

/// Runs `program` with `args` (argv[1…]; argv[0] is `program`) in a child
/// process and waits for it. Its stdout — and with `capture_stderr` its
/// stderr too — is captured; otherwise stderr is shared with ours. A
/// `program` without a '/' is looked up in PATH. Throws std::runtime_error
/// only when no child can be made (pipe, fork).
ChildExit run_child(const std::string& program, const std::vector<std::string>& args, bool capture_stderr);

/// What a worker printed, and what it used.
struct WorkerResult {
  std::string output;     ///< its standard output, trailing newlines removed
  long peak_rss_kib = 0;  ///< its peak resident set size, KiB
};

/// Runs a worker: this executable (/proc/self/exe; `program` in tests) with
/// `args`, its stdout and stderr captured. Returns its last output line
/// (the result) and forwards the lines before it (warnings) to our stderr.
/// Unless it exits 0, throws std::runtime_error "<what> failed: <message>"
/// with the worker's own last line (after its "error: ") as the message, or
/// how it ended ("exit code 4", "killed by signal 9 (Killed)") when it wrote
/// none; a signal is named after the message too.
WorkerResult run_self(const std::vector<std::string>& args, const std::string& what,
                      const std::string& program = "/proc/self/exe");

/// The interpreter the plots use unless told otherwise (`--python`):
/// /usr/bin/python3 (Debian's, given matplotlib by scripts/install-deps.sh)
/// when it exists, else python3 from PATH.
std::string default_python();

/// Runs the plotting script `script` (scripts/*.py, embedded at build time)
/// as `python -c script args…`, its output captured. Returns true when it
/// succeeded; else prints the warning above for `command` and `outputs`
/// (the files the script would have written) and returns false.
bool run_plot(const std::string& command, const char* script, const std::vector<std::string>& args,
              const std::string& outputs, const std::string& python = default_python());

}  // namespace dynkern::cli
