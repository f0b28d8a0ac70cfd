// The CLI's child processes (cli/process.hpp) against /bin/sh and python3
// children whose behaviour the test sets: exit codes, signals, programs that
// cannot be started, captured streams, peak memory, and the plotting policy
// (a warning naming the missing piece, never an exception).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include "process.hpp"
#include "support/temp_dir.hpp"

namespace dynkern::cli {
namespace {

using testing::TempDir;

// What `f` writes on stderr (fd 2 redirected to a file meanwhile).
std::string stderr_of(const std::function<void()>& f) {
  TempDir dir;
  const std::string path = dir.file("stderr");
  std::fflush(stderr);
  const int saved = ::dup(2);
  std::FILE* file = std::fopen(path.c_str(), "w");
  ::dup2(::fileno(file), 2);
  f();
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::fclose(file);
  return testing::read_text(path);
}

TEST(Process, ExitCodeAndCapturedStreams) {
  const ChildExit both = run_child("/bin/sh", {"-c", "echo out; echo err >&2; exit 3"}, true);
  EXPECT_TRUE(both.start_error.empty());
  EXPECT_EQ(both.exit_code, 3);
  EXPECT_EQ(both.signal, 0);
  EXPECT_FALSE(both.succeeded());
  EXPECT_EQ(both.output, "out\nerr\n");
  EXPECT_EQ(both.describe("/bin/sh"), "exit code 3");
  std::string out;
  const std::string err = stderr_of([&] { out = run_child("/bin/sh", {"-c", "echo out; echo err >&2"}, false).output; });
  EXPECT_EQ(out, "out\n");  // stderr is shared with ours, not captured
  EXPECT_EQ(err, "err\n");
}

TEST(Process, SignalsAndProgramsThatCannotStart) {
  const ChildExit killed = run_child("/bin/sh", {"-c", "kill -9 $$"}, true);
  EXPECT_EQ(killed.signal, 9);
  EXPECT_EQ(killed.exit_code, -1);
  EXPECT_EQ(killed.describe("/bin/sh").rfind("killed by signal 9 (", 0), 0u) << killed.describe("/bin/sh");
  for (const std::string program : {"/nonexistent/dynkern-child", "dynkern-no-such-program-on-path"}) {
    const ChildExit missing = run_child(program, {}, true);
    EXPECT_EQ(missing.start_error, "No such file or directory") << program;
    EXPECT_FALSE(missing.succeeded());
    EXPECT_EQ(missing.describe(program), "cannot run '" + program + "': No such file or directory");
  }
  // A program without a '/' is looked up in PATH.
  EXPECT_TRUE(run_child("true", {}, true).succeeded());
}

TEST(Process, PeakMemoryIsTheChildsOwn) {
  // A child that touches 128 MiB, and one that touches almost nothing.
  const ChildExit big = run_child("/usr/bin/python3", {"-c", "b = b'x' * (128 << 20); print(len(b))"}, false);
  ASSERT_TRUE(big.succeeded()) << big.describe("python3");
  EXPECT_EQ(big.output, "134217728\n");
  EXPECT_GE(big.peak_rss_kib, 128L * 1024);
  const ChildExit small = run_child("/bin/sh", {"-c", "exit 0"}, false);
  EXPECT_LT(small.peak_rss_kib, 64L * 1024);
}

TEST(Process, WorkerFailureIsAnErrorNamingHowItEnded) {
  const WorkerResult ok = run_self({"-c", "printf 'a,b\\n\\n'"}, "configuration x", "/bin/sh");
  EXPECT_EQ(ok.output, "a,b");  // trailing newlines removed
  EXPECT_GT(ok.peak_rss_kib, 0);
  try {
    run_self({"-c", "exit 4"}, "configuration x", "/bin/sh");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "configuration x failed: exit code 4");
  }
  // The worker's own last line (after "error: ") becomes the message; lines
  // before a successful worker's result are its warnings, not its result.
  try {
    run_self({"-c", "echo partial; echo 'dynkern x: error: n = 3 < rank 5' >&2; exit 1"}, "configuration x", "/bin/sh");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "configuration x failed: n = 3 < rank 5");
  }
  try {
    run_self({"-c", "kill -9 $$"}, "configuration x", "/bin/sh");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "configuration x failed: killed by signal 9 (Killed)");
  }
  const WorkerResult warned = run_self({"-c", "echo 'warning: w' >&2; echo 1,2"}, "configuration x", "/bin/sh");
  EXPECT_EQ(warned.output, "1,2");
  EXPECT_THROW(run_self({}, "configuration y", "/nonexistent/dynkern"), std::runtime_error);
}

TEST(Process, PlotFailuresAreOneLineWarnings) {
  TempDir dir;
  const std::string target = dir.file("out.txt");
  bool ok = false;
  // Success: the script runs as `python -c script args…`, so sys.argv[1] is the first argument.
  std::string err = stderr_of([&] { ok = run_plot("test", "import sys; open(sys.argv[1], 'w').write('ok')", {target}, target); });
  EXPECT_TRUE(ok);
  EXPECT_EQ(err, "");
  EXPECT_EQ(testing::read_text(target), "ok");
  // No interpreter.
  err = stderr_of([&] { ok = run_plot("test", "pass", {}, "a.png", "/nonexistent/python3"); });
  EXPECT_FALSE(ok);
  EXPECT_EQ(err, "dynkern test: warning: a.png not written: cannot run '/nonexistent/python3': No such file or "
                 "directory; python3 with matplotlib is needed (scripts/install-deps.sh, --python)\n");
  // A missing module (as matplotlib would be).
  err = stderr_of([&] { ok = run_plot("test", "import dynkern_no_such_module", {}, "a.png"); });
  EXPECT_FALSE(ok);
  EXPECT_EQ(err, "dynkern test: warning: a.png not written: python3 with matplotlib is needed (scripts/install-deps.sh, "
                 "--python): ModuleNotFoundError: No module named 'dynkern_no_such_module'\n");
  // The script itself fails.
  err = stderr_of([&] { ok = run_plot("test", "import sys; sys.exit('bad summary')", {}, "a.png"); });
  EXPECT_FALSE(ok);
  EXPECT_EQ(err, "dynkern test: warning: a.png not written: the plotting script failed, exit code 1: bad summary\n");
}

}  // namespace
}  // namespace dynkern::cli
