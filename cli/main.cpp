// dynkern: learn robot inverse dynamics with structured-kernel ridge regression.
#include <cstdio>
#include <exception>
#include <string>

#include "commands.hpp"
#include "dynkern/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dynkern: learn robot inverse dynamics (q, qd, qdd -> tau) with kernel ridge regression"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("dynkern 0.1.0"));
  dynkern::cli::add_fit_command(app);
  dynkern::cli::add_predict_command(app);
  dynkern::cli::add_rank_study_command(app);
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
