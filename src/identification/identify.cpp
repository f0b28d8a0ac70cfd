#include "dynkern/identification/identify.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include "dynkern/core/error.hpp"
#include "dynkern/identification/least_squares.hpp"
#include "dynkern/robot/rnea.hpp"
#include "dynkern/robot/sampling.hpp"

namespace dynkern {

namespace {

constexpr Index kRegressorBlock = 256;  // samples per regressor block
constexpr Index kChunkRows = 4096;      // rows per parallel chunk (at most kMaxChunks in all)
constexpr Index kMaxChunks = 32;

struct Chunk {
  int block;
  Index r0, r1;
};

// Fixed chunks of every block: a partition that depends on n and `blocks`
// only, so the ordered sum is the same at every thread count.
std::vector<Chunk> make_chunks(Index n, int blocks) {
  std::vector<Chunk> chunks;
  const Index per_block = std::max<Index>(1, kMaxChunks / blocks);
  for (int b = 0; b < blocks; ++b) {
    const Index b0 = n * b / blocks, b1 = n * (b + 1) / blocks;
    const Index count = std::clamp<Index>((b1 - b0 + kChunkRows - 1) / kChunkRows, 1, per_block);
    for (Index c = 0; c < count; ++c) {
      chunks.push_back({b, b0 + (b1 - b0) * c / count, b0 + (b1 - b0) * (c + 1) / count});
    }
  }
  return chunks;
}

// The normal equations of rows [r0, r1), the regressor built kRegressorBlock
// samples at a time.
void accumulate_rows(const RobotModel& robot, const MatrixCRef& x, const MatrixCRef& tau,
                     const RegressorOptions& regressor_options, Index r0, Index r1, NormalEquations& out) {
  const int n = robot.dof();
  const Index p = parameter_count(n);
  RneaWorkspace ws(robot);
  Matrix y(kRegressorBlock * n, p);
  Vector state(3 * n);
  for (Index s0 = r0; s0 < r1; s0 += kRegressorBlock) {
    const Index m = std::min(kRegressorBlock, r1 - s0);
    for (Index s = 0; s < m; ++s) {
      regressor_of_row(robot, ws, x, s0 + s, state.data(), y.data() + s * n, y.rows(), regressor_options);
    }
    out.add(y.topRows(m * n), tau.middleRows(s0, m));
  }
}

void check_data(const RobotModel& robot, const MatrixCRef& x, const MatrixCRef& tau) {
  const int n = robot.dof();
  if (n < 1) throw_invalid("robot", "at least one joint", "none");
  if (x.cols() != 3 * n) throw_invalid("x", std::to_string(3 * n) + " columns (q, qd, qdd)", std::to_string(x.cols()));
  if (tau.cols() != n) throw_invalid("tau", std::to_string(n) + " columns", std::to_string(tau.cols()));
  if (tau.rows() != x.rows()) throw_invalid("tau", std::to_string(x.rows()) + " rows", std::to_string(tau.rows()));
  if (!x.allFinite() || !tau.allFinite()) throw_invalid("data", "finite values", "NaN or Inf");
}

// L of the consistency metric: the mean distance between consecutive joint
// origins (the links' size), within [0.05, 2] m; 1 m when all are zero.
double robot_length_scale(const RobotModel& robot) {
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i < robot.dof(); ++i) {
    const double d = robot.joint(i).origin.translation().norm();
    if (d > 0.0) sum += d, ++count;
  }
  return count > 0 ? std::clamp(sum / count, 0.05, 2.0) : 1.0;
}

// Validation RSS summed over folds, per entry of the grid: fold k checked
// against the base least squares on the others, ridge towards `target`.
std::vector<double> ridge_cv_errors(const std::vector<LeastSquaresProblem>& folds, const std::vector<double>& grid,
                                    const Vector& target) {
  std::vector<double> errors;
  for (double mu : grid) {
    double total = 0.0;
    for (std::size_t k = 0; k < folds.size() && std::isfinite(total); ++k) {
      LeastSquaresProblem train;
      train.gram = Matrix::Zero(folds[k].parameters(), folds[k].parameters());
      train.rhs = Vector::Zero(folds[k].parameters());
      for (std::size_t l = 0; l < folds.size(); ++l) {
        if (l == k) continue;
        train.gram += folds[l].gram;
        train.rhs += folds[l].rhs;
        train.target_squares += folds[l].target_squares;
        train.rows += folds[l].rows;
      }
      BaseLeastSquaresOptions o;
      o.ridge = mu;
      o.ridge_target = target;
      const BaseLeastSquares fit = fit_base_least_squares(train, o);
      total += fit.status == Status::Successful ? folds[k].residual_sum_of_squares(fit.beta)
                                                : std::numeric_limits<double>::infinity();
    }
    errors.push_back(total);
  }
  return errors;
}

// The smallest weight whose validation error is the least up to rounding
// (1e-12 of the targets' energy: noise-free data give errors at that level
// for every weight, and then no regularisation is the choice).
double smallest_best(const std::vector<double>& grid, const std::vector<double>& errors, double target_squares) {
  const double best = *std::min_element(errors.begin(), errors.end());
  double chosen = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < grid.size(); ++k) {
    if (errors[k] <= best + 1e-12 * target_squares) chosen = std::min(chosen, grid[k]);
  }
  return chosen;
}

// Identification::base_covariance and joint_residual_variance (their
// formulas are documented there): per-joint sums of `total` restricted to
// the base columns, A inverted in the equilibrated form of
// fit_base_least_squares (D = diag(WᵀW)^(-1/2), A⁻¹ = D (DAD)⁻¹ D).
void identification_covariance(const NormalEquations& total, const Vector& joint_weights, Identification& id) {
  const int n = id.dof;
  const Index b = id.base.rank(), rows = total.samples() * n;
  if (rows <= b || b < 1 || id.parameters.size() != parameter_count(n)) return;
  std::vector<Index> cols;
  for (Index k : id.base.independent) cols.push_back(id.columns[static_cast<std::size_t>(k)]);
  std::vector<Matrix> g;
  Vector w2 = Vector::Ones(n), rss(n);
  if (joint_weights.size() == n) w2 = joint_weights.array().square();
  Matrix a = Matrix::Zero(b, b);
  const Vector& pi = id.parameters;
  for (int j = 0; j < n; ++j) {
    g.push_back(total.gram(j)(cols, cols));
    a += w2(j) * g.back();
    rss(j) = std::max(total.target_squares()(j) - 2.0 * pi.dot(total.rhs().col(j)) + pi.dot(total.gram(j) * pi), 0.0);
  }
  const double s = a.trace() > 0.0 ? a.trace() / static_cast<double>(b) : 1.0;
  Vector d(b);
  for (Index k = 0; k < b; ++k) d(k) = a(k, k) > 0.0 ? 1.0 / std::sqrt(a(k, k)) : 1.0;
  a.diagonal().array() += id.ridge * s;
  const Eigen::LDLT<Matrix> ldlt(d.asDiagonal() * a * d.asDiagonal());
  const Matrix ainv = d.asDiagonal() * ldlt.solve(Matrix::Identity(b, b)) * d.asDiagonal();
  Vector sigma2(n);
  for (int j = 0; j < n; ++j) {
    const double dof = static_cast<double>(total.samples()) - w2(j) * ainv.cwiseProduct(g[static_cast<std::size_t>(j)]).sum();
    if (!(dof > 0.0)) return;  // joint j's residual has no degree of freedom left
    sigma2(j) = rss(j) / dof;
  }
  Matrix m = (id.ridge * s * w2.dot(rss) / static_cast<double>(rows - b)) * Matrix::Identity(b, b);
  for (int j = 0; j < n; ++j) m += (w2(j) * w2(j) * sigma2(j)) * g[static_cast<std::size_t>(j)];
  const Matrix sigma = ainv * m * ainv;
  id.base_covariance = 0.5 * (sigma + sigma.transpose());
  id.joint_residual_variance = sigma2;
}

// The fit's options of an identification: consistency, ADMM with the
// identification's length scale, the nominal parameters with the prior
// (the ridge is set by the caller).
ParameterFitOptions parameter_fit_options(const RobotModel& robot, const IdentifyOptions& options,
                                          const Identification& id) {
  ParameterFitOptions fit;
  fit.consistency = options.consistency;
  fit.admm = options.admm;
  fit.admm.length_scale = id.length_scale;
  if (options.prior == MeanPrior::Nominal) fit.nominal = robot.parameters()(id.columns);
  return fit;
}

// fit_parameters on `problem`, and its result in `id` (status, π in the 13N layout, the robot with π).
void fit_and_record(const RobotModel& robot, const LeastSquaresProblem& problem, const ParameterLayout& layout,
                    const ParameterFitOptions& fit, Identification& id) {
  id.fit = fit_parameters(problem, id.base, layout, fit);
  id.status = id.fit.status;
  id.message = id.fit.message;
  id.parameters = Vector();
  if (id.fit.parameters.size() == static_cast<Index>(id.columns.size())) {
    id.parameters = Vector::Zero(parameter_count(robot.dof()));
    id.parameters(id.columns) = id.fit.parameters;
    id.robot = robot.with_parameters(id.parameters);
  }
}

}  // namespace

std::vector<NormalEquations> accumulate_normal_equations(const RobotModel& robot, const MatrixCRef& x,
                                                         const MatrixCRef& tau, const RegressorOptions& regressor_options,
                                                         int blocks) {
  check_data(robot, x, tau);
  regressor_options.validate();
  const Index rows = x.rows();
  if (blocks < 1 || blocks > rows) {
    throw_invalid("blocks", "1 <= blocks <= " + std::to_string(rows) + " (the rows)", std::to_string(blocks));
  }
  const int n = robot.dof();
  const std::vector<Chunk> chunks = make_chunks(rows, blocks);
  std::vector<NormalEquations> partial(chunks.size(), NormalEquations(n, parameter_count(n)));
  std::exception_ptr error;
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    try {
      accumulate_rows(robot, x, tau, regressor_options, chunks[c].r0, chunks[c].r1, partial[c]);
    } catch (...) {
#pragma omp critical(dynkern_identification_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  std::vector<NormalEquations> out(static_cast<std::size_t>(blocks), NormalEquations(n, parameter_count(n)));
  for (std::size_t c = 0; c < chunks.size(); ++c) out[static_cast<std::size_t>(chunks[c].block)].add(partial[c]);
  return out;
}

BaseParameters robot_base_parameters(const RobotModel& robot, const std::vector<Index>& columns,
                                     const RobotBaseOptions& options) {
  const int n = robot.dof();
  if (n < 1) throw_invalid("robot", "at least one joint", "none");
  const Index p = parameter_count(n);
  if (columns.empty()) throw_invalid("columns", "at least one", "none");
  for (Index c : columns) {
    if (c < 0 || c >= p) throw_invalid("columns", "indices in 0 .. " + std::to_string(p - 1), std::to_string(c));
  }
  if (options.states < 0) throw_invalid("states", ">= 0 (0: automatic)", std::to_string(options.states));
  options.regressor.validate();
  const Index states = options.states > 0 ? options.states : std::max<Index>(64, 4 * p / n);
  const Matrix x = sample_states(n, states, options.seed, joint_sampling(robot));
  Matrix y(states * n, p);
  RneaWorkspace ws(robot);
  Vector state(3 * n);
  for (Index s = 0; s < states; ++s) {
    regressor_of_row(robot, ws, x, s, state.data(), y.data() + s * n, y.rows(), options.regressor);
  }
  return find_base_parameters(y(Eigen::all, columns), options.qr);
}

void IdentifyOptions::validate() const {
  if (folds < 2) throw_invalid("folds", ">= 2", std::to_string(folds));
  // A negative ridge means "by cross-validation" with the prior, 0 without.
  if (!std::isfinite(ridge)) throw_invalid("ridge", "a finite value", format_value(ridge));
  if (ridge_grid.empty()) throw_invalid("ridge_grid", "at least one value", "none");
  for (double mu : ridge_grid) {
    if (!(mu >= 0.0) || !std::isfinite(mu)) throw_invalid("ridge_grid", "finite values >= 0", format_value(mu));
  }
  ConsistencyOptions a = admm;
  if (a.length_scale <= 0.0) a.length_scale = 1.0;  // "take the robot's"
  a.validate();
  base.qr.validate();
  regressor.validate();
}

Identification identify(const RobotModel& robot, const Dataset& data, const IdentifyOptions& options) {
  options.validate();
  const int n = robot.dof();
  if (data.dof != n) {
    throw_invalid("data", std::to_string(n) + " joints (the robot's)", std::to_string(data.dof) + " joints");
  }
  if (!data.has_tau()) throw_invalid("data", "torque columns tau1..tauN", "none");
  if (data.size() < 1) throw_invalid("data", "at least one sample", "none");

  Identification id;
  id.dof = n;
  id.samples = data.size();
  id.columns = options.terms.columns(n);
  const ParameterLayout layout = ParameterLayout::standard(n, options.terms);
  RobotBaseOptions base_options = options.base;
  base_options.regressor = options.regressor;  // the same Coulomb column as the data's
  id.base = robot_base_parameters(robot, id.columns, base_options);

  const bool cv = options.prior == MeanPrior::Nominal && options.ridge < 0.0;
  const int blocks = cv ? options.folds : 1;
  if (blocks > data.size()) {
    throw_invalid("folds", "at most the number of samples (" + std::to_string(data.size()) + ")", std::to_string(blocks));
  }
  const std::vector<NormalEquations> parts = accumulate_normal_equations(robot, data.X, data.tau, options.regressor, blocks);
  NormalEquations total(n, parameter_count(n));
  for (const NormalEquations& part : parts) total.add(part);
  const LeastSquaresProblem problem = total.stacked(options.joint_weights).restricted(id.columns);

  id.length_scale = options.admm.length_scale > 0.0 ? options.admm.length_scale : robot_length_scale(robot);
  ParameterFitOptions fit = parameter_fit_options(robot, options, id);
  id.ridge = std::max(options.ridge, 0.0);
  if (cv) {
    std::vector<LeastSquaresProblem> folds;
    for (const NormalEquations& part : parts) {
      folds.push_back(part.stacked(options.joint_weights).restricted(id.columns).restricted(id.base.independent));
    }
    id.cv_errors = ridge_cv_errors(folds, options.ridge_grid, id.base.base_values(fit.nominal));
    id.ridge = smallest_best(options.ridge_grid, id.cv_errors, problem.target_squares);
  }
  fit.ridge = id.ridge;
  fit_and_record(robot, problem, layout, fit, id);
  if (options.covariance && id.status == Status::Successful) identification_covariance(total, options.joint_weights, id);
  return id;
}

Identification refit_identification(const RobotModel& robot, const IdentifyOptions& options,
                                    const Identification& first, const LeastSquaresProblem& problem) {
  options.validate();
  const Index p = static_cast<Index>(first.columns.size());
  if (problem.parameters() != p) {
    throw_invalid("problem", std::to_string(p) + " parameters (the identification's columns)",
                  std::to_string(problem.parameters()));
  }
  problem.validate();
  Identification id = first;
  id.base_covariance = Matrix();
  id.joint_residual_variance = Vector();
  ParameterFitOptions fit = parameter_fit_options(robot, options, id);
  fit.ridge = id.ridge;
  fit_and_record(robot, problem, ParameterLayout::standard(robot.dof(), options.terms), fit, id);
  return id;
}

}  // namespace dynkern
