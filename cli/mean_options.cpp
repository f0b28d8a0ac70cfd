#include "mean_options.hpp"

#include <initializer_list>
#include <utility>

#include "dynkern/core/error.hpp"

namespace dynkern::cli {

namespace {

// The value named `text` among `choices`; InvalidArgument naming `option` otherwise.
template <class E>
E parse_choice(const std::string& option, const std::string& text,
               std::initializer_list<std::pair<const char*, E>> choices) {
  std::string names;
  for (const auto& [name, value] : choices) {
    if (text == name) return value;
    names += names.empty() ? name : std::string(" or ") + name;
  }
  throw_invalid(option, names, "'" + text + "'");
}

}  // namespace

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
  IdentifyOptions o;
  o.terms = MeanTerms::parse(a.terms, "--mean-terms");
  o.consistency = parse_choice<MeanConsistency>("--mean-consistency", a.consistency,
                                                {{"consistent", MeanConsistency::Physical}, {"none", MeanConsistency::None}});
  o.prior = parse_choice<MeanPrior>("--mean-prior", a.prior, {{"none", MeanPrior::None}, {"nominal", MeanPrior::Nominal}});
  return o;
}

}  // namespace dynkern::cli
