#include "dynkern/model/fit.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/progress.hpp"
#include "dynkern/solvers/exact.hpp"
#include "model/mean_fit.hpp"

namespace dynkern {

namespace {

bool same_kernel(const KernelParams& a, const KernelParams& b) {
  return a.type == b.type && a.dof == b.dof && a.sigma == b.sigma && a.sigma_rbfs == b.sigma_rbfs &&
         a.delta == b.delta && a.trace_scale == b.trace_scale && a.ignore_q == b.ignore_q;
}

// A spec's kernel parameters, checked before the data are seen (dof 0 = from
// the data: checked with the smallest N its ignore_q list allows).
void check_kernel(KernelParams p) {
  if (p.dof == 0 && p.inputs == 0) {
    p.dof = 1;
    for (int j : p.ignore_q) p.dof = std::max(p.dof, j + 1);
  }
  (void)Kernel(p);
}

// The joints of `specs` grouped into parts: equal kernel parameters (and,
// for sparse + low-rank, an equal taper radius) share one part.
std::vector<std::vector<int>> group_joints(const std::vector<JointSpec>& specs, bool by_radius) {
  std::vector<std::vector<int>> groups;
  std::vector<bool> grouped(specs.size(), false);
  for (std::size_t j = 0; j < specs.size(); ++j) {
    if (grouped[j]) continue;
    std::vector<int> group;
    for (std::size_t c = j; c < specs.size(); ++c) {
      if (!grouped[c] && same_kernel(specs[c].kernel, specs[j].kernel) &&
          (!by_radius || specs[c].taper_radius == specs[j].taper_radius)) {
        group.push_back(static_cast<int>(c));
        grouped[c] = true;
      }
    }
    groups.push_back(std::move(group));
  }
  return groups;
}

// The training set's layout: a robot's 3N inputs, or general data (rbf
// only); `samples` rows in all (over every rank when distributed).
void check_training_data(const Dataset& train, Index samples) {
  if (!train.general() && (train.dof < 1 || train.X.cols() != 3 * train.dof)) {
    throw_invalid("training inputs", "3N columns with N >= 1", std::to_string(train.X.cols()) + " columns");
  }
  if (train.general() && train.X.cols() < 1) throw_invalid("training inputs", ">= 1 column x1..xd", "none");
  if (!train.has_tau()) {
    throw_invalid("training data", train.general() ? "output columns y1..yk" : "torque columns tau1..tauN", "none");
  }
  if (samples < 1) throw_invalid("training data", ">= 1 sample", "0");
}

// A spec's kernel on this training set: the robot's N, or rbf on its d general inputs.
void fit_kernel_to_data(KernelParams& k, const Dataset& train) {
  if (train.general()) {
    if (k.type != KernelType::Rbf) {
      throw_invalid("kernel", std::string("rbf on general data (x1..xd, y1..yk); ") + to_string(k.type) +
                                  " needs the robot layout (q, qd, qdd of N joints)",
                    to_string(k.type));
    }
    if (k.inputs == 0) k.inputs = static_cast<int>(train.X.cols());
    if (k.inputs != train.X.cols() || k.dof != 0) {
      throw_invalid("kernel inputs", std::to_string(train.X.cols()) + " (from the data)", std::to_string(k.inputs));
    }
    return;
  }
  if (k.dof == 0) k.dof = train.dof;
  if (k.dof != train.dof || k.inputs != 0) {
    throw_invalid("kernel dof", std::to_string(train.dof) + " (from the data)", std::to_string(k.dof));
  }
}

}  // namespace

void FitOptions::validate() const {
  const bool radius = make_solver(*this)->uses_taper_radius();  // validates the solver's options
  for (const JointSpec& s : joints) {
    check_kernel(s.kernel);
    expand_lambda({s.lambda}, 1);
    if (radius && (!(s.taper_radius > 0.0) || !std::isfinite(s.taper_radius))) {
      throw_invalid("taper radius", "a finite value > 0 (required by the sparse-lowrank solver)",
                    format_value(s.taper_radius));
    }
    if (!radius && s.taper_radius != 0.0) {
      throw_invalid("taper radius", std::string("none: only the sparse-lowrank solver takes one, not ") + to_string(solver),
                    format_value(s.taper_radius));
    }
  }
  if (scale_inputs) {
    // One scaling per model: all joints' kernels see the same inputs (rbf also scales q).
    for (const JointSpec& s : joints) {
      if ((s.kernel.type == KernelType::Rbf) != (joints.front().kernel.type == KernelType::Rbf)) {
        throw_invalid("scale_inputs with per-joint kernels", "all joints rbf or none", "a mix");
      }
    }
  }
}

Index FitResult::rank() const { return parts.empty() ? 0 : parts.front().rank(); }

double FitResult::jitter() const {
  double j = 0.0;
  for (const PartSummary& p : parts) j = std::max(j, p.jitter());
  return j;
}

FitResult fit_parts(const TrainingData& data, const std::vector<JointSpec>& specs, const Solver& solver) {
  const int N = data.dof;
  if (specs.size() != static_cast<std::size_t>(N)) {
    throw_invalid("joint specs", std::to_string(N) + " (one per joint)", std::to_string(specs.size()));
  }
  const distributed::Partition* rows = data.rows.comm != nullptr ? &data.rows : nullptr;
  if (rows != nullptr) {
    rows->comm->run([&] {
      if (solver.cv_distribution() == CvDistribution::None) {
        throw InvalidArgument(std::string("the ") + to_string(solver.kind()) +
                              " solver runs on one process (start it without mpirun, or with -np 1)");
      }
    });
  }
  FitResult result;
  Model& model = result.model;
  model.dof = N;
  model.inputs = data.inputs;
  model.solver = to_string(solver.kind());
  model.input = data.input;
  model.target = data.target;
  const std::vector<std::vector<int>> groups = group_joints(specs, solver.uses_taper_radius());
  for (const std::vector<int>& joints : groups) {
    const JointSpec& spec = specs[static_cast<std::size_t>(joints.front())];
    const Kernel base(spec.kernel);
    const PointSet points = base.prepare(data.X);
    // mkl: the trace scale of the training inputs (all ranks' when distributed)
    const Kernel kernel = rows != nullptr ? base.fitted_to(*rows, points) : base.fitted_to(points);
    std::vector<double> lambda;
    Matrix targets(data.Y.rows(), static_cast<Index>(joints.size()));
    for (std::size_t c = 0; c < joints.size(); ++c) {
      lambda.push_back(specs[static_cast<std::size_t>(joints[c])].lambda);
      targets.col(static_cast<Index>(c)) = data.Y.col(joints[c]);
    }
    PartFit fit = solver.fit({kernel, points, data.X, targets, joints, lambda, spec.taper_radius, rows});
    if (fit.summary) result.parts.push_back(std::move(*fit.summary));
    if (fit.status != Status::Successful) {
      result.status = fit.status;
      result.message = fit.message;
      return result;
    }
    model.parts.push_back(std::move(*fit.part));
    detail::progress_step(static_cast<Index>(model.parts.size()), static_cast<Index>(groups.size()));
  }
  model.finalize();
  result.status = Status::Successful;
  return result;
}

namespace {

// fit_model's checks of the options, and one spec per joint, fitted to the
// data's layout (the data are checked by the caller).
std::vector<JointSpec> joint_specs(const Dataset& train, const FitOptions& options) {
  const int N = train.outputs();
  if (options.joints.size() != 1 && options.joints.size() != static_cast<std::size_t>(N)) {
    throw_invalid("joint specs", "1 or " + std::to_string(N), std::to_string(options.joints.size()));
  }
  options.validate();
  std::vector<JointSpec> specs(static_cast<std::size_t>(N), options.joints.front());
  if (options.joints.size() == static_cast<std::size_t>(N)) specs = options.joints;
  for (JointSpec& s : specs) fit_kernel_to_data(s.kernel, train);
  return specs;
}

}  // namespace

FitResult fit_model(const Dataset& train, const FitOptions& options) {
  const detail::ProgressScope progress(options.progress);
  check_training_data(train, train.size());
  if (options.mean) {
    FitOptions kernels = options;
    kernels.mean.reset();
    if (options.joints.empty()) {
      options.validate();
      return detail::fit_with_mean(train, *options.mean, options, {});
    }
    return detail::fit_with_mean(train, *options.mean, options,
                                 [&](const Dataset& residual) { return fit_model(residual, kernels); });
  }
  const std::vector<JointSpec> specs = joint_specs(train, options);
  const std::unique_ptr<Solver> solver = make_solver(options);
  const TrainingData data =
      preprocess(train, options.scale_inputs, options.standardize_targets, specs.front().kernel.type);
  return fit_parts(data, specs, *solver);
}

FitResult fit_model(const distributed::LocalDataset& train, const FitOptions& options) {
  const distributed::Partition& rows = train.rows;
  rows.validate();
  if (options.mean && rows.comm->size() == 1) return fit_model(train.data, options);
  std::vector<JointSpec> specs;
  std::unique_ptr<Solver> solver;
  rows.comm->run([&] {
    if (options.mean) detail::refuse_distributed_mean();
    check_training_data(train.data, rows.total);
    specs = joint_specs(train.data, options);
    solver = make_solver(options);
  });
  const TrainingData data =
      preprocess(rows, train.data, options.scale_inputs, options.standardize_targets, specs.front().kernel.type);
  return fit_parts(data, specs, *solver);
}

}  // namespace dynkern
