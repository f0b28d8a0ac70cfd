#include "dynkern/model/solver.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

#include "model/part_traits.hpp"
#include "model/solvers/solvers.hpp"

namespace dynkern {

namespace {

// The one place that knows every solver: its kind, name and factory.
struct SolverEntry {
  SolverKind kind;
  const char* name;
  std::unique_ptr<Solver> (*make)(const SolverOptions&);
};

constexpr SolverEntry kSolvers[] = {
    {SolverKind::Exact, "exact", &detail::make_exact_solver},
    {SolverKind::Nystrom, "nystrom", &detail::make_nystrom_solver},
    {SolverKind::RandomFeatures, "rff", &detail::make_random_feature_solver},
    {SolverKind::SparseLowRank, "sparse-lowrank", &detail::make_sparse_lowrank_solver},
};

const SolverEntry& entry(SolverKind kind) {
  for (const SolverEntry& e : kSolvers) {
    if (e.kind == kind) return e;
  }
  throw_invalid("solver", solver_names(), std::to_string(static_cast<int>(kind)));
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

const char* to_string(SolverKind solver) {
  for (const SolverEntry& e : kSolvers) {
    if (e.kind == solver) return e.name;
  }
  return "unknown";
}

std::string solver_names() {
  std::string names;
  for (const SolverEntry& e : kSolvers) names += std::string(names.empty() ? "" : ", ") + e.name;
  return names;
}

SolverKind parse_solver_kind(std::string_view name) {
  for (const SolverEntry& e : kSolvers) {
    if (name == e.name) return e.kind;
  }
  throw_invalid("solver", "one of " + solver_names(), "'" + std::string(name) + "'");
}

void SolverOptions::validate() const { (void)make_solver(*this); }

std::unique_ptr<Solver> make_solver(const SolverOptions& options) { return entry(options.solver).make(options); }

std::vector<double> Solver::default_taper_radii(const PointSet&) const { return {}; }

Matrix Solver::training_residual(ModelPart part, const PartProblem& problem) const {
  // The part writes its predictions into its joints' columns of an n × N
  // matrix; column c of Y is joint problem.joints[c].
  detail::PartShape shape;
  shape.dof = problem.joints.empty() ? 0 : *std::max_element(problem.joints.begin(), problem.joints.end()) + 1;
  const KernelParams params = problem.kernel.params();
  if (params.inputs > 0) {
    shape.general_inputs = params.inputs;
  } else {
    shape.input_dof = problem.kernel.dof();
  }
  Matrix predicted = Matrix::Zero(problem.Y.rows(), shape.dof);
  detail::visit_part(part, [&](auto& p, auto traits) {
    traits.finalize(p, shape, "training residual");
    traits.predict(p, problem.X, TileOptions{}, predicted);
  });
  Matrix residual(problem.Y.rows(), problem.Y.cols());
  for (Index c = 0; c < residual.cols(); ++c) {
    residual.col(c) = problem.Y.col(c) - predicted.col(problem.joints[static_cast<std::size_t>(c)]);
  }
  return residual;
}

Index PartSummary::rank() const {
  return std::visit(
      [](const auto& d) -> Index {
        using D = std::remove_cvref_t<decltype(d)>;
        if constexpr (std::is_same_v<D, ExactSummary>) return d.samples;
        else if constexpr (std::is_same_v<D, NystromSummary>) return d.centres;
        else if constexpr (std::is_same_v<D, FeatureSummary>) return d.features;
        else return d.stats.rank;
      },
      details);
}

double PartSummary::jitter() const {
  return std::visit(
      [](const auto& d) -> double {
        using D = std::remove_cvref_t<decltype(d)>;
        if constexpr (std::is_same_v<D, NystromSummary> || std::is_same_v<D, SparseLowRankSummary>) return d.jitter;
        else return 0.0;
      },
      details);
}

std::vector<std::string> PartSummary::describe() const {
  return std::visit(
      [](const auto& d) -> std::vector<std::string> {
        using D = std::remove_cvref_t<decltype(d)>;
        if constexpr (std::is_same_v<D, ExactSummary>) {
          return {"exact KRR, " + std::to_string(d.samples) + " samples"};
        } else if constexpr (std::is_same_v<D, NystromSummary>) {
          return {"Nystrom KRR, " + std::to_string(d.centres) + " centres, jitter " + short_number(d.jitter) + ", " +
                  to_string(d.formulation) + " formulation" +
                  (d.condition_estimate > 0.0 ? " (cond(K_mm) ~ " + short_number(d.condition_estimate) + ")" : "")};
        } else if constexpr (std::is_same_v<D, FeatureSummary>) {
          return {"random features, D = " + std::to_string(d.features)};
        } else {
          const SparseLowRankStats& s = d.stats;
          const double mib = 1.0 / (1024.0 * 1024.0);
          char l1[512], l2[256], l3[512];
          std::snprintf(l1, sizeof l1,
                        "n = %ld, m = %ld, nnz(S) = %ld (%.1f neighbours per sample, %s search), nnz(L) = %.0f "
                        "(fill %.2f, %s, %s ordering), %d factorization%s",
                        static_cast<long>(s.samples), static_cast<long>(s.rank), static_cast<long>(s.nnz), s.neighbours,
                        s.neighbour_search.c_str(), s.factor_nnz, s.fill, s.supernodal ? "supernodal" : "simplicial",
                        s.ordering.c_str(), s.factorizations, s.factorizations == 1 ? "" : "s");
          std::snprintf(l2, sizeof l2, "memory: U %.1f MiB, S %.1f MiB, CHOLMOD peak %.1f MiB", s.basis_bytes * mib,
                        s.sparse_bytes * mib, s.factor_bytes * mib);
          std::snprintf(l3, sizeof l3,
                        "time: centres %.3f s, basis %.3f s, neighbours %.3f s, assembly %.3f s, analysis %.3f s, "
                        "factorization %.3f s, solves %.3f s, total %.3f s",
                        s.centre_seconds, s.basis_seconds, s.neighbour_seconds, s.assembly_seconds, s.analysis_seconds,
                        s.factor_seconds, s.solve_seconds, s.total_seconds);
          return {"sparse + low-rank KRR, " + std::to_string(s.rank) + " centres, taper radius " +
                      short_number(d.taper_radius) + ", jitter " + short_number(d.jitter),
                  l1, l2, l3};
        }
      },
      details);
}

}  // namespace dynkern
