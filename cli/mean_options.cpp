#include "mean_options.hpp"

#include "dynkern/identification/mean_settings.hpp"

namespace dynkern::cli {

bool MeanArgs::any_given() const {
  for (const CLI::Option* o : options) {
    if (o != nullptr && o->count() > 0) return true;
  }
  return false;
}

void add_mean_options(CLI::App* cmd, MeanArgs& args, const std::string& prior_cv) {
  args.options[0] = cmd->add_option("--mean-terms", args.terms, "columns of the model: a subset of rigid,viscous,coulomb,offset")
                        ->capture_default_str();
  args.options[1] = cmd->add_option("--mean-consistency", args.consistency,
                                    "consistent: every link a possible rigid body, friction >= 0; none: plain least squares")
                        ->capture_default_str();
  args.options[2] = cmd->add_option("--mean-prior", args.prior,
                                    "nominal: regularise towards the robot file's parameters (weight by " + prior_cv +
                                        "); none")
                        ->capture_default_str();
}

IdentifyOptions identify_options(const MeanArgs& a) {
  return dynkern::identify_options(MeanSettingsText{a.terms, a.consistency, a.prior},
                          MeanSettingsNames{"--mean-terms", "--mean-consistency", "--mean-prior"});
}

}  // namespace dynkern::cli
