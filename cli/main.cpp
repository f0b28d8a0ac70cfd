// dynkern: learn robot inverse dynamics with structured-kernel ridge regression.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "commands.hpp"
#include "dynkern/core/error.hpp"

int main(int argc, char** argv) {
  // OpenMP worker threads that spin-wait between parallel regions compete with
  // OpenBLAS's own threads on a small machine (measured: 5x slower
  // cross-validation on 2 cores). libgomp reads its wait policy when it is
  // loaded, so the tool re-executes itself once with a passive policy unless
  // the user chose one (docs/design.md, "Threads").
  if (std::getenv("OMP_WAIT_POLICY") == nullptr && ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1) == 0) {
    ::execv("/proc/self/exe", argv);  // returns only on failure: then run as we are
  }
  CLI::App app{"dynkern: learn robot inverse dynamics (q, qd, qdd -> tau) with kernel ridge regression"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("dynkern 0.1.0"));
  dynkern::cli::add_fit_command(app);
  dynkern::cli::add_predict_command(app);
  dynkern::cli::add_rank_study_command(app);
  dynkern::cli::add_simulate_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::string command = "dynkern";
    for (const CLI::App* sub : app.get_subcommands()) command += " " + sub->get_name();
    std::fprintf(stderr, "%s: error: %s\n", command.c_str(), e.what());
    return 1;
  }
  return 0;
}
