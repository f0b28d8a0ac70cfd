// dynkern: learn robot inverse dynamics with structured-kernel ridge regression.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "commands.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/distributed/communicator.hpp"

int main(int argc, char** argv) {
  // Two process-wide settings that libgomp and glibc read only at start-up,
  // so the tool re-executes itself once with them unless the user chose
  // otherwise (docs/design.md, "Threads" and "Memory"):
  // - OMP_WAIT_POLICY=PASSIVE: spinning OpenMP workers starve OpenBLAS's own
  //   threads on a small machine (measured: 5x slower cross-validation);
  // - GLIBC_TUNABLES=glibc.malloc.hugetlb=1: large buffers on transparent
  //   huge pages (first touch of a 200 MB Gram matrix is far cheaper).
  bool changed = false;
  if (std::getenv("OMP_WAIT_POLICY") == nullptr) changed |= ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1) == 0;
  if (std::getenv("GLIBC_TUNABLES") == nullptr) changed |= ::setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1) == 0;
  if (changed) ::execv("/proc/self/exe", argv);  // returns only on failure: then run as we are

  // Under mpirun/srun (and in a build with DYNKERN_MPI) every process joins
  // MPI_COMM_WORLD here, after the re-execution; otherwise nothing changes.
  // Only rank 0 prints (docs/distributed.md).
  dynkern::distributed::Session session(&argc, &argv);
  const dynkern::distributed::Communicator& world = dynkern::distributed::world();
  if (world.rank() != 0) static_cast<void>(std::freopen("/dev/null", "w", stdout));

  CLI::App app{"dynkern: learn robot inverse dynamics (q, qd, qdd -> tau) with kernel ridge regression"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("dynkern 0.1.0"));
  const bool quiet = world.rank() != 0;
  dynkern::cli::add_fit_command(app);
  dynkern::cli::add_predict_command(app);
  dynkern::cli::add_rank_study_command(app);
  dynkern::cli::add_simulate_command(app);
  dynkern::cli::add_experiment_command(app);
  dynkern::cli::add_check_invariance_command(app);
  dynkern::cli::add_convert_command(app);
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
    std::string what = e.what();
    for (char& c : what) {
      if (c == '\n') c = ' ';
    }
    if (!quiet) std::fprintf(stderr, "%s: error: %s (see %s --help)\n", command.c_str(), what.c_str(), command.c_str());
    return 2;
  } catch (const std::exception& e) {
    name_command();
    // An error every rank agreed on (Communicator::check) is printed once,
    // by rank 0, and every rank exits. Any other error of one rank, with
    // others possibly waiting in a collective call, ends all of them.
    const bool agreed = dynamic_cast<const dynkern::distributed::AgreedError*>(&e) != nullptr;
    if (world.size() > 1 && !agreed) {
      std::fprintf(stderr, "%s: error: %s (rank %d)\n", command.c_str(), e.what(), world.rank());
      std::fflush(stderr);
      dynkern::distributed::abort_all(1);
    }
    if (!quiet) std::fprintf(stderr, "%s: error: %s\n", command.c_str(), e.what());
    return 1;
  }
  return 0;
}
