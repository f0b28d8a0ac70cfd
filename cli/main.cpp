// dynkern: learn robot inverse dynamics with structured-kernel ridge regression.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "commands.hpp"
#include "dynkern/core/error.hpp"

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
    std::string what = e.what();
    for (char& c : what) {
      if (c == '\n') c = ' ';
    }
    std::fprintf(stderr, "%s: error: %s (see %s --help)\n", command.c_str(), what.c_str(), command.c_str());
    return 2;
  } catch (const std::exception& e) {
    for (const CLI::App* sub : app.get_subcommands()) command += " " + sub->get_name();
    std::fprintf(stderr, "%s: error: %s\n", command.c_str(), e.what());
    return 1;
  }
  return 0;
}
