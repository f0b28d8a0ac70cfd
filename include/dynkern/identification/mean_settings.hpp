#pragma once
/// \file
/// The physics mean's three settings as text (`dynkern fit` / `identify`
/// flags --mean-terms, --mean-consistency, --mean-prior; Python's
/// `mean_terms`, `mean_consistency`, `mean_prior`) read into
/// `IdentifyOptions`, one parser for every front end.

#include <string>

#include "dynkern/identification/identify.hpp"

namespace dynkern {

/// The settings' texts; the defaults are the front ends' defaults.
struct MeanSettingsText {
  std::string terms = "rigid,viscous,coulomb,offset";  ///< a subset, comma-separated
  std::string consistency = "consistent";              ///< consistent | none
  std::string prior = "none";                          ///< none | nominal
};

/// What the front end calls each setting in its messages ("--mean-terms", or "mean_terms").
struct MeanSettingsNames {
  std::string terms;
  std::string consistency;
  std::string prior;
};

/// `IdentifyOptions` with the three settings read (the rest default).
/// Throws `InvalidArgument` naming the setting by `names` and listing the
/// accepted values for an unknown value ("--mean-prior: expected none or
/// nominal, got 'x'").
IdentifyOptions identify_options(const MeanSettingsText& text, const MeanSettingsNames& names);

}  // namespace dynkern
