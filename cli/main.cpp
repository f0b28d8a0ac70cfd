// dynkern: learn robot inverse dynamics with structured-kernel ridge regression.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/resources.hpp"
#include "dynkern/io/atomic_file.hpp"

namespace {

// One line of at most kMaxMessage characters: CLI11's messages and the
// library's quote values the user gave, which may be long or hold newlines.
std::string one_line(std::string text) {
  constexpr std::size_t kMaxMessage = 1000;
  for (char& c : text) {
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  }
  if (text.size() > kMaxMessage) text = text.substr(0, kMaxMessage) + "\xE2\x80\xA6";
  return text;
}

int run(int argc, char** argv) {
  // Two process-wide settings that libgomp and glibc read only at start-up,
  // so the tool re-executes itself once with them unless the user chose
  // otherwise (docs/design.md, "Threads" and "Memory"):
  // - OMP_WAIT_POLICY=PASSIVE: spinning OpenMP workers starve OpenBLAS's own
  //   threads on a small machine (measured: 5x slower cross-validation);
  // - GLIBC_TUNABLES=glibc.malloc.hugetlb=1: large buffers on transparent
  //   huge pages (first touch of a 200 MB Gram matrix is far cheaper);
  // - OPENBLAS_NUM_THREADS=1: OpenBLAS starts no worker threads when it is
  //   loaded (each maps a 128 MiB buffer and, under a tight ulimit -v,
  //   retries that forever, hanging the process at exit); dynkern raises
  //   the count only inside the lapack Cholesky backend (docs/design.md,
  //   "Threads").
  bool changed = false;
  if (std::getenv("OMP_WAIT_POLICY") == nullptr) changed |= ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1) == 0;
  if (std::getenv("GLIBC_TUNABLES") == nullptr) changed |= ::setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1) == 0;
  if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr) changed |= ::setenv("OPENBLAS_NUM_THREADS", "1", 1) == 0;
  if (changed) ::execv("/proc/self/exe", argv);  // returns only on failure: then run as we are
  // An interrupted command removes its temporary files (docs/guide.md,
  // "What a failed command leaves behind").
  dynkern::remove_temporary_files_on_signals();

  CLI::App app{"dynkern: learn robot inverse dynamics (q, qd, qdd -> tau) with kernel ridge regression"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("dynkern 0.1.0"));
  dynkern::cli::add_fit_command(app);
  dynkern::cli::add_predict_command(app);
  dynkern::cli::add_rank_study_command(app);
  dynkern::cli::add_simulate_command(app);
  dynkern::cli::add_experiment_command(app);
  dynkern::cli::add_check_invariance_command(app);
  dynkern::cli::add_identify_command(app);
  dynkern::cli::check_option_values(app);
  std::string command = "dynkern";
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    for (const CLI::App* sub : app.get_subcommands()) command += " " + sub->get_name();
    std::fprintf(stderr, "%s: error: %s (see %s --help)\n", command.c_str(), one_line(e.what()).c_str(), command.c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    for (const CLI::App* sub : app.get_subcommands()) command += " " + sub->get_name();
    std::fprintf(stderr, "%s: error: out of memory: an allocation failed (available: %s; docs/guide.md, \"Limits\")\n",
                 command.c_str(), dynkern::memory_budget().describe().c_str());
    return 1;
  } catch (const std::exception& e) {
    for (const CLI::App* sub : app.get_subcommands()) command += " " + sub->get_name();
    std::fprintf(stderr, "%s: error: %s\n", command.c_str(), one_line(e.what()).c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const int code = run(argc, argv);
  // Every output is committed and closed by now. Leave without the exit
  // handlers of the shared libraries: OpenBLAS's joins its worker threads,
  // and a worker stuck retrying the mmap of its buffer under a tight ulimit -v
  // (OPENBLAS_NUM_THREADS set by the user) would hang the process forever
  // after "model written" (measured: docs/design.md, "Threads").
  std::cout.flush();
  std::fflush(nullptr);
  std::_Exit(code);
}
