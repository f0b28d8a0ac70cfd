#pragma once
// The options of a robot's parametric model that `identify` and `fit --mean
// rbd` share: --mean-terms, --mean-consistency, --mean-prior
// (docs/identification.md).

#include <CLI/CLI.hpp>
#include <string>

#include "dynkern/identification/identify.hpp"

namespace dynkern::cli {

struct MeanArgs {
  std::string terms = "rigid,viscous,coulomb,offset";
  std::string consistency = "consistent";
  std::string prior = "none";
  /// Whether any of the three was given (fit refuses them without --mean).
  bool any_given() const;
  CLI::Option* options[3] = {nullptr, nullptr, nullptr};
};

/// Adds --mean-terms, --mean-consistency and --mean-prior to `cmd`;
/// `prior_cv` says how the prior's weight is chosen (for the help text).
void add_mean_options(CLI::App* cmd, MeanArgs& args, const std::string& prior_cv);

/// The identification options of the three flags (throws InvalidArgument
/// naming the flag for an unknown value).
IdentifyOptions identify_options(const MeanArgs& args);

}  // namespace dynkern::cli
