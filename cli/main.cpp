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
#include "dynkern/distributed/communicator.hpp"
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

// Reports a failed command: "<command>: error: <message>". An error every
// rank agreed on (Communicator::check) is printed once, by rank 0, and every
// rank exits; any other error of one rank, with others possibly waiting in a
// collective call, is printed by that rank and ends all of them.
void report_failure(const std::string& command, const std::string& message, bool agreed) {
  const dynkern::distributed::Communicator& world = dynkern::distributed::world();
  if (world.size() > 1 && !agreed) {
    std::fprintf(stderr, "%s: error: %s (rank %d)\n", command.c_str(), message.c_str(), world.rank());
    std::fflush(stderr);
    dynkern::distributed::abort_all(1);
  }
  if (world.rank() == 0) std::fprintf(stderr, "%s: error: %s\n", command.c_str(), message.c_str());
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

  // Under mpirun/srun (and in a build with DYNKERN_MPI) every process joins
  // MPI_COMM_WORLD here, after the re-execution; otherwise nothing changes.
  // Only rank 0 prints (docs/distributed.md).
  dynkern::distributed::Session session(&argc, &argv);
  const dynkern::distributed::Communicator& world = dynkern::distributed::world();
  if (world.rank() != 0) static_cast<void>(std::freopen("/dev/null", "w", stdout));
  const bool quiet = world.rank() != 0;

  CLI::App app{"dynkern: learn robot inverse dynamics (q, qd, qdd -> tau) with kernel ridge regression"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("dynkern 0.1.0"));
  dynkern::cli::add_fit_command(app);
  dynkern::cli::add_predict_command(app);
  dynkern::cli::add_rank_study_command(app);
  dynkern::cli::add_simulate_command(app);
  dynkern::cli::add_experiment_command(app);
  dynkern::cli::add_check_invariance_command(app);
  dynkern::cli::add_convert_command(app);
  dynkern::cli::add_identify_command(app);
  dynkern::cli::check_option_values(app);
  std::string command = "dynkern";
  const std::string named = dynkern::cli::subcommand_in(app, argc, argv);
  auto name_command = [&] {
    for (const CLI::App* sub : app.get_subcommands()) command += " " + sub->get_name();
    if (command == "dynkern" && !named.empty()) command += " " + named;  // failed before parsing
  };
  try {
    dynkern::cli::require_distributed_support(named);
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return quiet ? 0 : app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return quiet ? 0 : app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return quiet ? 0 : app.exit(e);
  } catch (const CLI::ParseError& e) {  // the same on every rank (the same arguments)
    name_command();
    if (!quiet) {
      std::fprintf(stderr, "%s: error: %s (see %s --help)\n", command.c_str(), one_line(e.what()).c_str(),
                   command.c_str());
    }
    return 2;
  } catch (const std::bad_alloc&) {
    name_command();
    report_failure(command,
                   "out of memory: an allocation failed (available: " + dynkern::memory_budget().describe() +
                       "; docs/guide.md, \"Limits\")",
                   false);
    return 1;
  } catch (const std::exception& e) {
    name_command();
    report_failure(command, one_line(e.what()), dynamic_cast<const dynkern::distributed::AgreedError*>(&e) != nullptr);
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
