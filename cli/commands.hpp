#pragma once
// Registration of the dynkern sub-commands, one file each (cli/cmd_<name>.cpp).
// Each adds its sub-command and options to the app and sets a callback that
// runs it; errors are thrown and turned into one-line messages by main.

#include <CLI/CLI.hpp>
#include <string>

namespace dynkern::cli {

void add_fit_command(CLI::App& app);
void add_predict_command(CLI::App& app);
void add_rank_study_command(CLI::App& app);
void add_simulate_command(CLI::App& app);
void add_experiment_command(CLI::App& app);
void add_check_invariance_command(CLI::App& app);
void add_convert_command(CLI::App& app);

/// The first argument that names a sub-command of `app`, or "".
std::string subcommand_in(const CLI::App& app, int argc, char** argv);

/// Under mpirun with more than one process: throws (agreed on every rank)
/// unless the sub-command `name` runs distributed (convert, experiment, fit, predict, rank-study;
/// docs/distributed.md). Does nothing with one process.
void require_distributed_support(const std::string& name);
void add_identify_command(CLI::App& app);

}  // namespace dynkern::cli
