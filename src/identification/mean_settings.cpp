#include "dynkern/identification/mean_settings.hpp"

#include <initializer_list>
#include <utility>

#include "dynkern/core/error.hpp"

namespace dynkern {

namespace {

// The value named `text` among `choices`; InvalidArgument naming `setting` otherwise.
template <class E>
E parse_choice(const std::string& setting, const std::string& text,
               std::initializer_list<std::pair<const char*, E>> choices) {
  std::string names;
  for (const auto& [name, value] : choices) {
    if (text == name) return value;
    names += names.empty() ? name : std::string(" or ") + name;
  }
  throw_invalid(setting, names, "'" + text + "'");
}

}  // namespace

IdentifyOptions identify_options(const MeanSettingsText& text, const MeanSettingsNames& names) {
  IdentifyOptions o;
  o.terms = MeanTerms::parse(text.terms, names.terms);
  o.consistency = parse_choice<MeanConsistency>(names.consistency, text.consistency,
                                                {{"consistent", MeanConsistency::Physical}, {"none", MeanConsistency::None}});
  o.prior = parse_choice<MeanPrior>(names.prior, text.prior, {{"none", MeanPrior::None}, {"nominal", MeanPrior::Nominal}});
  return o;
}

}  // namespace dynkern
