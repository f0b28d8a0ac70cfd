// What runs under mpirun with more than one process (docs/distributed.md).
#include <cstring>
#include <string>

#include "commands.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/distributed/communicator.hpp"

namespace dynkern::cli {

std::string subcommand_in(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      if (sub->get_name() == argv[i]) return argv[i];
    }
  }
  return "";
}

void require_distributed_support(const std::string& name) {
  const distributed::Communicator& world = distributed::world();
  if (world.size() == 1) return;
  world.run([&] {
    for (const char* distributed : {"convert", "experiment", "fit", "predict", "rank-study"}) {
      if (name.empty() || name == distributed) return;
    }
    throw InvalidArgument("runs on one process (start it without mpirun, or with -np 1); under mpirun with " +
                          std::to_string(world.size()) + " processes: convert, experiment, fit, predict, rank-study");
  });
}

}  // namespace dynkern::cli
