#include "process.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string_view>

extern char** environ;

namespace dynkern::cli {

namespace {

std::string last_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const auto nl = text.rfind('\n');
  return nl == std::string::npos ? text : text.substr(nl + 1);
}

// A pipe whose ends are closed on exec (the child's copy of the write end
// is dup2'ed onto its stdout first).
void make_pipe(int fds[2]) {
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
}

// A child's environment: ours without the MPI launcher's variables
// (OMPI_*, PMIX_*, PMI_*), so that a child of an MPI rank runs as a process
// of its own, not as a rank (docs/distributed.md). Built before fork: the
// child only calls exec.
std::vector<std::string> child_environment() {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view v(*e);
    if (!v.starts_with("OMPI_") && !v.starts_with("PMIX_") && !v.starts_with("PMI_")) env.emplace_back(v);
  }
  return env;
}

// In the child: exec `program`, or report exec's errno on `status_fd`.
[[noreturn]] void exec_child(const std::string& program, std::vector<char*>& argv, std::vector<char*>& envp,
                             int out_fd, int status_fd, bool capture_stderr) {
  ::dup2(out_fd, STDOUT_FILENO);
  if (capture_stderr) ::dup2(out_fd, STDERR_FILENO);
  if (program.find('/') == std::string::npos) {
    ::execvpe(program.c_str(), argv.data(), envp.data());
  } else {
    ::execve(program.c_str(), argv.data(), envp.data());
  }
  const int error = errno;
  [[maybe_unused]] const ssize_t written = ::write(status_fd, &error, sizeof error);
  ::_exit(127);
}

std::string read_all(int fd) {
  std::string text;
  char buffer[4096];
  for (;;) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;
    text.append(buffer, static_cast<std::size_t>(got));
  }
  return text;
}

}  // namespace

std::string ChildExit::describe(const std::string& program) const {
  if (!start_error.empty()) return "cannot run '" + program + "': " + start_error;
  if (signal != 0) return "killed by signal " + std::to_string(signal) + " (" + ::strsignal(signal) + ")";
  return "exit code " + std::to_string(exit_code);
}

ChildExit run_child(const std::string& program, const std::vector<std::string>& args, bool capture_stderr) {
  std::vector<std::string> words = {program};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::vector<std::string> env = child_environment();
  std::vector<char*> envp;
  for (std::string& v : env) envp.push_back(v.data());
  envp.push_back(nullptr);
  int out[2], status[2];
  make_pipe(out);
  make_pipe(status);
  std::fflush(stdout);  // nothing buffered may be written twice
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {out[0], out[1], status[0], status[1]}) ::close(fd);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) exec_child(program, argv, envp, out[1], status[1], capture_stderr);
  ::close(out[1]);
  ::close(status[1]);
  ChildExit result;
  result.output = read_all(out[0]);
  ::close(out[0]);
  int exec_errno = 0;
  if (::read(status[0], &exec_errno, sizeof exec_errno) == static_cast<ssize_t>(sizeof exec_errno)) {
    result.start_error = std::strerror(exec_errno);
  }
  ::close(status[0]);
  int wstatus = 0;
  struct rusage usage {};
  while (::wait4(pid, &wstatus, 0, &usage) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(wstatus)) result.exit_code = WEXITSTATUS(wstatus);
  if (WIFSIGNALED(wstatus)) result.signal = WTERMSIG(wstatus);
  result.peak_rss_kib = usage.ru_maxrss;
  return result;
}

WorkerResult run_self(const std::vector<std::string>& args, const std::string& what, const std::string& program) {
  // stderr captured too, so that a failing worker's one-line message becomes
  // part of ours; the worker prints its result as its last stdout line.
  ChildExit e = run_child(program, args, true);
  std::string text = std::move(e.output);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (!e.succeeded()) {
    std::string message = last_line(text);
    if (const auto at = message.find("error: "); at != std::string::npos) message = message.substr(at + 7);
    const std::string how = e.describe(program);
    if (message.empty() || !e.start_error.empty()) message = how;
    else if (e.signal != 0) message += " (" + how + ")";
    throw std::runtime_error(what + " failed: " + message);
  }
  const auto nl = text.rfind('\n');
  if (nl != std::string::npos) {
    std::fputs(text.substr(0, nl + 1).c_str(), stderr);  // a successful worker's warnings
    text.erase(0, nl + 1);
  }
  return {std::move(text), e.peak_rss_kib};
}

std::string default_python() { return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

bool run_plot(const std::string& command, const char* script, const std::vector<std::string>& args,
              const std::string& outputs, const std::string& python) {
  std::vector<std::string> words = {"-c", script};
  words.insert(words.end(), args.begin(), args.end());
  const ChildExit e = run_child(python, words, true);
  if (e.succeeded()) return true;
  const std::string last = last_line(e.output);
  std::string reason;
  if (!e.start_error.empty()) {
    reason = e.describe(python) + "; python3 with matplotlib is needed (scripts/install-deps.sh, --python)";
  } else if (last.find("No module named") != std::string::npos) {
    reason = "python3 with matplotlib is needed (scripts/install-deps.sh, --python): " + last;
  } else {
    reason = "the plotting script failed, " + e.describe(python) + (last.empty() ? "" : ": " + last);
  }
  std::fprintf(stderr, "dynkern %s: warning: %s not written: %s\n", command.c_str(), outputs.c_str(), reason.c_str());
  return false;
}

}  // namespace dynkern::cli
