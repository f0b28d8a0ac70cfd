// dynkern convert: a data set from CSV to HDF5 or back (docs/distributed.md).
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "dynkern/distributed/data.hpp"
#include "files.hpp"

namespace dynkern::cli {

namespace {

struct ConvertArgs {
  std::string data;
  std::string out;
  int threads = 0;
};

void run_convert(const ConvertArgs& a) {
  const distributed::Communicator& world = distributed::world();
  const CommandFiles files = CommandFiles().input("--data", a.data).output("--out", a.out);
  world.run([&] { files.check(); });  // --out may not be --data
  std::FILE* report = files.writes_standard_output() && world.rank() == 0 ? stderr : stdout;  // --out -
  apply_threads(a.threads);
  Stopwatch clock;
  const distributed::LocalDataset local = distributed::read_dataset(world, a.data, TauColumns::Optional);
  distributed::write_dataset(world, a.out, local.data);
  std::fprintf(report, "convert: %ld samples, N = %d%s, %s -> %s (%d process%s, %.3f s)\n", static_cast<long>(local.rows.total),
              local.data.dof, local.data.has_tau() ? ", with tau" : "", a.data.c_str(), a.out.c_str(), world.size(),
              world.size() == 1 ? "" : "es", clock.seconds());
}

}  // namespace

void add_convert_command(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand(
      "convert", "Convert a data set between CSV and HDF5 (.h5: datasets q, qd, qdd, tau of n x N; parallel under mpirun)");
  cmd->add_option("--data", args->data, "input data set: CSV, or HDF5 (.h5, .hdf5)")->required();
  cmd->add_option("--out", args->out, "output data set: CSV, or HDF5 (.h5, .hdf5); written atomically")->required();
  cmd->add_option("--threads", args->threads, "threads per process (0 = all cores, shared by the processes of a node)")
      ->capture_default_str();
  cmd->callback([args] { run_convert(*args); });
}

}  // namespace dynkern::cli
