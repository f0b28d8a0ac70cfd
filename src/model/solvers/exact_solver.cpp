// The exact solver strategy (solvers/exact.hpp): one Cholesky fit, and
// cross-validation on sub-blocks of one Gram matrix per kernel value with a
// λ path per fold (solvers/lambda_path.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/selection/folds.hpp"
#include "model/solvers/solvers.hpp"
#include "solvers/products.hpp"
#include "core/numbers.hpp"

namespace dynkern::detail {

namespace {


// out(i, j) = w1·A(rows_i, cols_j) + w2·B(rows_i, cols_j) (B optional).
void gather(const Matrix& a, double w1, const Matrix* b, double w2, const std::vector<Index>& rows,
            const std::vector<Index>& cols, Matrix& out) {
  out.resize(static_cast<Index>(rows.size()), static_cast<Index>(cols.size()));
  const Index nr = out.rows();
#pragma omp parallel for schedule(static)
  for (Index j = 0; j < out.cols(); ++j) {
    const Index cj = cols[static_cast<std::size_t>(j)];
    const double* ca = a.col(cj).data();
    double* o = out.col(j).data();
    if (b == nullptr) {
      for (Index i = 0; i < nr; ++i) o[i] = w1 * ca[rows[static_cast<std::size_t>(i)]];
    } else {
      const double* cb = b->col(cj).data();
      for (Index i = 0; i < nr; ++i) {
        const Index r = rows[static_cast<std::size_t>(i)];
        o[i] = w1 * ca[r] + w2 * cb[r];
      }
    }
  }
}

std::vector<Index> all_rows(Index n) {
  std::vector<Index> rows(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) rows[static_cast<std::size_t>(i)] = i;
  return rows;
}

Matrix gather_rows(const MatrixCRef& m, const std::vector<Index>& rows) {
  Matrix out(static_cast<Index>(rows.size()), m.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Index>(i)) = m.row(rows[i]);
  return out;
}

// A Gram matrix on all training points, kept while consecutive
// configurations ask for the same kernel (mkl: its pol and rbfs parts).
struct CachedGram {
  bool valid = false;
  KernelParams params;
  Matrix k;

  const Matrix& get(const Kernel& kernel, const PointSet& points, const TileOptions& tiles) {
    const KernelParams p = kernel.params();
    if (!valid || p.type != params.type || p.sigma != params.sigma || p.ignore_q != params.ignore_q) {
      k = gram_symmetric(kernel, points, tiles);
      params = p;
      valid = true;
    }
    return k;
  }
};

// Exact CV: the Gram matrix of a configuration on all samples (mkl: its pol
// and rbfs parts, weighted per fold with δ·n_R/tr K_pol[R] and 1 − δ), the
// fold's training block and validation rows gathered from it, and a λ path
// per fold.
class ExactCv final : public CvSession {
 public:
  ExactCv(const CvData& data, const ExactOptions& options) : data_(data), options_(options) {
    int folds = 0;
    for (int f : data.folds) folds = std::max(folds, f + 1);
    for (int f = 0; f < folds; ++f) {
      train_.push_back(fold_indices(data.folds, f, false));
      valid_.push_back(fold_indices(data.folds, f, true));
    }
  }

  CvErrors errors(const Kernel& kernel, const PointSet& points) override {
    const KernelParams p = kernel.params();
    const std::size_t nl = data_.lambdas.size();
    std::vector<Vector> sse(nl, Vector::Zero(data_.Y.cols()));
    const Matrix* a = nullptr;
    const Matrix* b = nullptr;
    if (p.type == KernelType::Mkl) {
      const JointSelection joints(p.dof, p.ignore_q);
      a = &pol_.get(PolKernel(p.dof, p.sigma, joints), points, options_.tiles);
      b = &rbfs_.get(RbfsKernel(p.dof, p.sigma_rbfs, joints), points, options_.tiles);
    } else {
      a = &single_.get(kernel, points, options_.tiles);
    }
    if (!a->allFinite() || (b != nullptr && !b->allFinite())) {
      return {Status::NumericalIssue,
              "the kernel matrix of " + kernel.describe() +
                  " has non-finite entries: the inputs' magnitudes overflow it (scale the inputs)",
              {}};
    }
    for (std::size_t f = 0; f < train_.size(); ++f) evaluate_fold(f, *a, b, p.delta, sse);
    CvErrors e;
    e.status = Status::Successful;
    Matrix mse(static_cast<Index>(nl), data_.Y.cols());
    for (std::size_t l = 0; l < nl; ++l) mse.row(static_cast<Index>(l)) = sse[l].transpose() / static_cast<double>(data_.Y.rows());
    e.mse.push_back(std::move(mse));
    return e;
  }

  const CvStats& stats() const override { return stats_; }

 private:
  // Adds fold f's squared validation errors for every λ to `sse` (+inf where its system failed).
  void evaluate_fold(std::size_t f, const Matrix& a, const Matrix* b, double delta, std::vector<Vector>& sse) {
    const std::vector<Index>& R = train_[f];
    const std::vector<Index>& F = valid_[f];
    double w1 = 1.0;
    double w2 = 0.0;
    if (b != nullptr) {
      double trace = 0.0;
      for (Index i : R) trace += a(i, i);
      w1 = delta * static_cast<double>(R.size()) / trace;  // δ · n_R / tr K_pol[R]
      w2 = 1.0 - delta;
    }
    gather(a, w1, b, w2, R, R, krr_);
    gather(a, w1, b, w2, F, R, kfr_);
    Matrix yr = gather_rows(data_.Y, R);
    const Matrix yf = gather_rows(data_.Y, F);
    Vector offset = Vector::Zero(data_.Y.cols());
    if (data_.center_targets) {
      offset = yr.colwise().mean().transpose();
      yr.rowwise() -= offset.transpose();
    }
    LambdaPathStats path;
    const std::vector<LambdaSolution> sols = solve_lambda_path(krr_, yr, data_.lambdas, data_.lambda_path, &path);
    stats_.factorizations += path.factorizations;
    stats_.cg_solves += path.cg_solves;
    stats_.cg_iterations += path.cg_iterations;
    stats_.cg_fallbacks += path.cg_fallbacks;
    for (std::size_t l = 0; l < sols.size(); ++l) {
      if (sols[l].status != Status::Successful) {
        sse[l].setConstant(kInf);
        ++stats_.failures;
        continue;
      }
      Matrix residual = yf;  // yf − (Kfr·α + offset)
      add_product_nn(residual, kfr_, sols[l].x, -1.0);
      residual.rowwise() -= offset.transpose();
      sse[l] += residual.array().square().colwise().sum().matrix().transpose();
    }
  }

  CvData data_;
  ExactOptions options_;
  std::vector<std::vector<Index>> train_, valid_;
  CachedGram single_, pol_, rbfs_;
  Matrix krr_, kfr_;
  CvStats stats_;
};

class ExactSolver final : public Solver {
 public:
  explicit ExactSolver(const ExactOptions& options) : options_(options) { options_.tiles.validate(); }
  SolverKind kind() const override { return SolverKind::Exact; }

  // Distributed: on ScaLAPACK's grid over the ranks; the part holds every
  // training input (gathered on every rank), α in global row order.
  CvDistribution cv_distribution() const override { return CvDistribution::Candidates; }

  PartFit fit(const PartProblem& p) const override {
    ExactFit f = p.rows != nullptr ? fit_exact(*p.rows, p.kernel, p.points, p.Y, p.lambda, options_)
                                   : fit_exact(p.kernel, p.points, p.Y, p.lambda, options_);
    PartFit out;
    out.status = f.status;
    out.message = f.message;
    if (f.status != Status::Successful) return out;
    Matrix inputs = p.rows != nullptr ? distributed::gather_rows(*p.rows, p.X, all_rows(p.rows->total)) : Matrix(p.X);
    out.summary = PartSummary{p.joints, p.kernel.describe(), ExactSummary{inputs.rows()}};
    PartVariance variance{signal_variance(f.target_quadratic, inputs.rows()), std::move(f.variance)};
    out.part = ExpansionPart{p.kernel, p.joints, p.lambda, std::move(inputs), std::move(f.alpha), {}, std::move(variance)};
    return out;
  }

  std::unique_ptr<CvSession> cross_validation(const CvData& data) const override {
    return std::make_unique<ExactCv>(data, options_);
  }
  std::string failure_hint() const override {
    return "K + lambda*I was not numerically positive definite in some fold: include larger lambda values";
  }
  double kernel_error(const ModelPart&, const MatrixCRef&) const override { return 0.0; }
  // Y − Kα = λα for α = (K + λI)⁻¹Y.
  Matrix training_residual(ModelPart part, const PartProblem& problem) const override {
    return ridge_residual(std::get<ExpansionPart>(part).alpha, problem.lambda);
  }

 private:
  ExactOptions options_;
};

}  // namespace

std::unique_ptr<Solver> make_exact_solver(const SolverOptions& options) {
  ExactOptions o = options.exact;
  o.keep_variance = options.store_variance;
  return std::make_unique<ExactSolver>(o);
}

}  // namespace dynkern::detail
