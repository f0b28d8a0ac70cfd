#include "dynkern/identification/parameter_fit.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "identification/consistent_fit.hpp"

namespace dynkern {

namespace {

// Steps 2 and 3 of the header: a consistent completion, else the constrained
// least squares.
void fit_consistent(const LeastSquaresProblem& problem, const BaseParameters& base, const detail::ConsistencyGeometry& g,
                    const detail::AffineSet& set, const ParameterFitOptions& options, ParameterFit& fit) {
  const detail::BaseObjective objective = detail::base_objective(problem, base, fit.least_squares.beta, options.ridge);
  const detail::Completion c = detail::consistent_completion(g, set, fit.parameters, options.admm, objective);
  fit.iterations = c.admm_iterations;
  fit.newton_steps = c.newton_steps;
  if (c.status != Status::Successful) {
    fit.status = c.status;
    fit.message = "the consistent completion broke down (singular metric)";
    return;
  }
  if (c.found) {
    fit.outcome = ConsistencyOutcome::Completion;
    fit.parameters = c.parameters;
    fit.active_constraints = c.active;
    return;
  }
  fit.outcome = ConsistencyOutcome::Constrained;
  const detail::Constrained k = detail::constrained_least_squares(problem, base, g, options, objective);
  fit.newton_steps += k.newton_steps;
  fit.active_constraints = k.active;
  fit.parameters = k.parameters;
  fit.status = k.status;
  if (k.status == Status::NumericalIssue) {
    fit.message = "the constrained least squares broke down (singular normal matrix)";
  } else if (k.status == Status::NotConverging) {
    fit.message = "the constrained least squares did not reach its tolerance (its parameters are consistent)";
  }
}

void report_consistency(const ParameterLayout& layout, ParameterFit& fit) {
  fit.link_min_eigenvalue.resize(static_cast<Index>(layout.links.size()));
  fit.link_consistent.clear();
  for (std::size_t i = 0; i < layout.links.size(); ++i) {
    Vector link(kLinkParameters);
    for (int k = 0; k < kLinkParameters; ++k) link(k) = fit.parameters(layout.links[i][static_cast<std::size_t>(k)]);
    const Vector ev = pseudo_inertia_eigenvalues(link);
    fit.link_min_eigenvalue(static_cast<Index>(i)) = ev(0);
    fit.link_consistent.push_back(ev(0) >= 0.0);
  }
  fit.nonnegative_satisfied.clear();
  for (Index k : layout.nonnegative) fit.nonnegative_satisfied.push_back(fit.parameters(k) >= 0.0);
}

}  // namespace

ParameterLayout ParameterLayout::standard(int dof, const MeanTerms& terms) {
  const std::vector<Index> columns = terms.columns(dof);
  ParameterLayout layout;
  layout.parameters = static_cast<Index>(columns.size());
  std::vector<Index> local(static_cast<std::size_t>(parameter_count(dof)), -1);
  for (std::size_t k = 0; k < columns.size(); ++k) {
    local[static_cast<std::size_t>(columns[k])] = static_cast<Index>(k);
    layout.names.push_back(standard_parameter_name(dof, columns[k]));
  }
  if (terms.rigid) {
    for (int i = 0; i < dof; ++i) {
      std::array<Index, kLinkParameters> link{};
      for (int k = 0; k < kLinkParameters; ++k) {
        link[static_cast<std::size_t>(k)] = local[static_cast<std::size_t>(link_parameter_index(i, k))];
      }
      layout.links.push_back(link);
    }
  }
  for (int j = 0; j < dof; ++j) {
    for (FrictionTerm t : {FrictionTerm::Viscous, FrictionTerm::Coulomb}) {
      const Index k = local[static_cast<std::size_t>(friction_parameter_index(dof, j, t))];
      if (k >= 0) layout.nonnegative.push_back(k);
    }
  }
  return layout;
}

void ParameterLayout::validate() const {
  std::vector<bool> used(static_cast<std::size_t>(std::max<Index>(parameters, 0)), false);
  const auto use = [&](Index k) {
    if (k < 0 || k >= parameters) throw_invalid("layout index", "0 <= k < " + std::to_string(parameters), std::to_string(k));
    if (used[static_cast<std::size_t>(k)]) throw_invalid("layout index", "each parameter at most once", std::to_string(k) + " twice");
    used[static_cast<std::size_t>(k)] = true;
  };
  for (const auto& link : links) {
    for (Index k : link) use(k);
  }
  for (Index k : nonnegative) use(k);
  if (static_cast<Index>(names.size()) != parameters) {
    throw_invalid("layout names", std::to_string(parameters), std::to_string(names.size()));
  }
}

void ConsistencyOptions::validate() const {
  if (max_iterations < 1) throw_invalid("max_iterations", ">= 1", std::to_string(max_iterations));
  if (!(tolerance > 0.0 && tolerance < 1.0)) throw_invalid("tolerance", "a value in (0, 1)", format_value(tolerance));
  if (!(margin > 0.0 && margin < 0.1)) throw_invalid("margin", "a value in (0, 0.1)", format_value(margin));
  if (!(length_scale > 0.0) || !std::isfinite(length_scale)) {
    throw_invalid("length_scale", "a finite value > 0", format_value(length_scale));
  }
}

void ParameterFitOptions::validate() const {
  if (!(ridge >= 0.0) || !std::isfinite(ridge)) throw_invalid("ridge", "a finite value >= 0", format_value(ridge));
  if (!nominal.allFinite()) throw_invalid("nominal", "finite values", "NaN or Inf");
  admm.validate();
}

ParameterFit fit_parameters(const LeastSquaresProblem& problem, const BaseParameters& base, const ParameterLayout& layout,
                            const ParameterFitOptions& options) {
  options.validate();
  problem.validate();
  layout.validate();
  const Index p = problem.parameters();
  if (base.parameters != p || layout.parameters != p) {
    throw_invalid("base parameters and layout", std::to_string(p) + " parameters",
                  std::to_string(base.parameters) + " and " + std::to_string(layout.parameters));
  }
  if (options.nominal.size() != 0 && options.nominal.size() != p) {
    throw_invalid("nominal", std::to_string(p) + " entries (or none)", std::to_string(options.nominal.size()));
  }
  if (base.rank() == 0) throw_invalid("base parameters", "at least one", "none (the regressor is zero)");

  ParameterFit fit;
  BaseLeastSquaresOptions ls;
  ls.ridge = options.ridge;
  if (options.nominal.size() > 0) ls.ridge_target = base.base_values(options.nominal);
  fit.least_squares = fit_base_least_squares(problem.restricted(base.independent), ls);
  if (fit.least_squares.status != Status::Successful) {
    fit.status = fit.least_squares.status;
    fit.message = fit.least_squares.message;
    return fit;
  }
  detail::ConsistencyGeometry g = detail::make_geometry(layout, options);
  const detail::AffineSet set = detail::affine_set(base, fit.least_squares.beta);
  fit.parameters = detail::closest_point(g, set);
  fit.status = Status::Successful;
  if (options.consistency == MeanConsistency::Physical) fit_consistent(problem, base, g, set, options, fit);
  fit.base_values = base.base_values(fit.parameters);
  fit.residual_sum_of_squares = problem.residual_sum_of_squares(fit.parameters);
  report_consistency(layout, fit);
  return fit;
}

}  // namespace dynkern
