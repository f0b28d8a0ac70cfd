// The JSON document of `dynkern identify --out` (docs/identification.md,
// "Reading the output").
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "dynkern/identification/identify.hpp"

namespace dynkern {

namespace {

using nlohmann::ordered_json;

// JSON has no NaN or infinity: they are written as null.
ordered_json number(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

const char* outcome_name(ConsistencyOutcome o) {
  switch (o) {
    case ConsistencyOutcome::NotRequested:
      return "least-squares";
    case ConsistencyOutcome::Completion:
      return "completion";
    case ConsistencyOutcome::Constrained:
      return "constrained";
  }
  return "least-squares";
}

ordered_json links_json(const Identification& id) {
  ordered_json links = ordered_json::array();
  const ParameterFit& f = id.fit;
  for (int i = 0; i < static_cast<int>(f.link_consistent.size()); ++i) {
    const Vector p = id.parameters.segment(Index{kLinkParameters} * i, kLinkParameters);
    const Inertial& in = id.robot.joint(i).inertial;
    ordered_json l;
    l["link"] = i + 1;
    l["name"] = id.robot.joint(i).link;
    l["mass"] = number(p(0));
    l["first_moment"] = {number(p(1)), number(p(2)), number(p(3))};
    l["inertia_origin"] = {{"xx", number(p(4))}, {"xy", number(p(5))}, {"xz", number(p(6))},
                           {"yy", number(p(7))}, {"yz", number(p(8))}, {"zz", number(p(9))}};
    l["com"] = {number(in.com.x()), number(in.com.y()), number(in.com.z())};
    l["inertia_com"] = {{"xx", number(in.inertia(0, 0))}, {"xy", number(in.inertia(0, 1))},
                        {"xz", number(in.inertia(0, 2))}, {"yy", number(in.inertia(1, 1))},
                        {"yz", number(in.inertia(1, 2))}, {"zz", number(in.inertia(2, 2))}};
    l["pseudo_inertia_min_eigenvalue"] = number(f.link_min_eigenvalue(i));
    l["consistent"] = static_cast<bool>(f.link_consistent[static_cast<std::size_t>(i)]);
    links.push_back(l);
  }
  return links;
}

ordered_json friction_json(const Identification& id) {
  ordered_json friction = ordered_json::array();
  for (int j = 0; j < id.dof; ++j) {
    ordered_json f;
    f["joint"] = j + 1;
    f["name"] = id.robot.joint(j).name;
    f["viscous"] = number(id.parameters(friction_parameter_index(id.dof, j, FrictionTerm::Viscous)));
    f["coulomb"] = number(id.parameters(friction_parameter_index(id.dof, j, FrictionTerm::Coulomb)));
    f["offset"] = number(id.parameters(friction_parameter_index(id.dof, j, FrictionTerm::Offset)));
    friction.push_back(f);
  }
  return friction;
}

ordered_json base_json(const Identification& id) {
  std::vector<std::string> names;
  for (Index c : id.columns) names.push_back(standard_parameter_name(id.dof, c));
  const std::vector<std::string> lines = id.base.describe(names);
  const BaseLeastSquares& ls = id.fit.least_squares;
  ordered_json base = ordered_json::array();
  for (Index i = 0; i < id.base.rank(); ++i) {
    const std::string& line = lines[static_cast<std::size_t>(i)];
    ordered_json b;
    b["name"] = line.substr(0, line.find(" = "));
    b["combination"] = line.substr(line.find(" = ") + 3);
    b["value"] = ls.beta.size() > i ? number(ls.beta(i)) : ordered_json(nullptr);
    b["standard_error"] = ls.standard_errors.size() > i ? number(ls.standard_errors(i)) : ordered_json(nullptr);
    b["fitted"] = id.fit.base_values.size() > i ? number(id.fit.base_values(i)) : ordered_json(nullptr);
    base.push_back(b);
  }
  return base;
}

}  // namespace

std::string describe_identification(const Identification& id) {
  const ParameterFit& f = id.fit;
  int consistent = 0;
  for (bool b : f.link_consistent) consistent += b ? 1 : 0;
  const char* outcome = f.outcome == ConsistencyOutcome::Completion    ? "consistent completion (least-squares predictions)"
                        : f.outcome == ConsistencyOutcome::Constrained ? "constrained fit (no consistent completion)"
                                                                       : "least squares (no consistency constraint)";
  char cond[48];
  std::snprintf(cond, sizeof cond, "%.4g", f.least_squares.condition_number);
  return std::to_string(id.base.rank()) + " of " + std::to_string(id.columns.size()) +
         " parameters identifiable (base), condition number " + cond + ", " + outcome + ", " +
         std::to_string(consistent) + " of " + std::to_string(f.link_consistent.size()) + " links physically consistent";
}

std::string identification_to_json(const Identification& id) {
  const ParameterFit& f = id.fit;
  const double rows = static_cast<double>(f.least_squares.residual_sum_of_squares >= 0 ? id.samples * id.dof : 1);
  ordered_json j;
  j["dof"] = id.dof;
  j["samples"] = id.samples;
  j["outcome"] = outcome_name(f.outcome);
  j["predictions_equal_least_squares"] = f.outcome != ConsistencyOutcome::Constrained;
  j["physically_consistent"] = [&] {
    bool all = true;
    for (bool b : f.link_consistent) all = all && b;
    for (bool b : f.nonnegative_satisfied) all = all && b;
    return all;
  }();
  j["condition_number"] = number(f.least_squares.condition_number);
  j["condition_number_unscaled"] = number(f.least_squares.condition_number_unscaled);
  j["residual_rms"] = number(std::sqrt(f.residual_sum_of_squares / rows));
  j["least_squares_residual_rms"] = number(std::sqrt(f.least_squares.residual_sum_of_squares / rows));
  j["ridge"] = number(id.ridge);
  if (!id.cv_errors.empty()) {
    ordered_json cv = ordered_json::array();
    for (double e : id.cv_errors) cv.push_back(number(e));
    j["cv_validation_rss"] = cv;
  }
  j["length_scale"] = number(id.length_scale);
  j["admm_iterations"] = f.iterations;
  j["newton_steps"] = f.newton_steps;
  j["active_constraints"] = f.active_constraints;
  j["links"] = links_json(id);
  j["friction"] = friction_json(id);
  j["base_parameters"] = base_json(id);
  ordered_json params = ordered_json::object();
  for (std::size_t k = 0; k < id.columns.size(); ++k) {
    params[standard_parameter_name(id.dof, id.columns[k])] = number(id.parameters(id.columns[k]));
  }
  j["parameters"] = params;
  return j.dump(2) + "\n";
}

}  // namespace dynkern
