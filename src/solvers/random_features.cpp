#include "dynkern/solvers/random_features.hpp"

#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "dynkern/core/random.hpp"
#include "dynkern/core/resources.hpp"
#include "dynkern/solvers/exact.hpp"
#include "dynkern/tiles/gram.hpp"
#include "core/progress.hpp"
#include "solvers/lowrank_detail.hpp"

namespace dynkern {

namespace {

constexpr std::uint64_t kGaussianStream = 0x21;
constexpr std::uint64_t kProductStream = 0x22;
constexpr std::uint64_t kAngleStream = 0x23;
constexpr std::uint64_t kSignStream = 0x24;
constexpr Index kChunk = 256;  // rows per parallel task of the feature evaluation

using Vec = xsimd::batch<double>;
constexpr Index kLanes = static_cast<Index>(Vec::size);

// cos and sin of arg[0..len) into c and s (scaled), in full SIMD vectors
// (the tail is padded), so each value depends only on its argument.
void sincos_scaled(const double* arg, Index len, double scale, double* c, double* s) {
  Index i = 0;
  for (; i + kLanes <= len; i += kLanes) {
    const auto [sv, cv] = xsimd::sincos(Vec::load_unaligned(arg + i));
    (cv * scale).store_unaligned(c + i);
    (sv * scale).store_unaligned(s + i);
  }
  if (i < len) {
    alignas(64) double a[kLanes] = {};
    alignas(64) double cb[kLanes];
    alignas(64) double sb[kLanes];
    std::copy(arg + i, arg + len, a);
    const auto [sv, cv] = xsimd::sincos(Vec::load_aligned(a));
    (cv * scale).store_aligned(cb);
    (sv * scale).store_aligned(sb);
    std::copy(cb, cb + (len - i), c + i);
    std::copy(sb, sb + (len - i), s + i);
  }
}

// out = A·W (Eigen's single-threaded product: the same operations whatever
// the thread count).
void project(const MatrixCRef& a, const MatrixCRef& w, Matrix& out) { out.noalias() = a * w; }

// cos and sin of every entry of arg (scaled) into c and s (same shape).
void sincos_matrix(const Matrix& arg, double scale, Matrix& c, Matrix& s) {
  c.resize(arg.rows(), arg.cols());
  s.resize(arg.rows(), arg.cols());
  sincos_scaled(arg.data(), arg.size(), scale, c.data(), s.data());
}

Index pairs_of(Index features) { return features / 2; }

int active_count(const KernelParams& p) { return p.dof - static_cast<int>(p.ignore_q.size()); }

std::vector<int> active_joints(const KernelParams& p) {
  return JointSelection(p.dof, p.ignore_q).active();
}

// The exact velocity/acceleration features a = (q̈/√N, q̇⊗q̇/N) of rows of X.
Matrix av_features(const MatrixCRef& X, int N) {
  const Index p = N + N * (N + 1) / 2;
  Matrix a(X.rows(), p);
  const double rn = 1.0 / std::sqrt(static_cast<double>(N));
  for (int k = 0; k < N; ++k) a.col(k) = X.col(2 * N + k) * rn;
  Index c = N;
  for (int k = 0; k < N; ++k) {
    for (int l = k; l < N; ++l) {
      const double w = (k == l ? 1.0 : std::sqrt(2.0)) / N;
      a.col(c++) = (X.col(N + k).array() * X.col(N + l).array() * w).matrix();
    }
  }
  return a;
}

double pol_constant(const KernelParams& p) {
  return std::pow(p.sigma / (1.0 + p.sigma), active_count(p));
}

Index ipow(Index b, int e) {
  Index r = 1;
  for (int i = 0; i < e; ++i) r *= b;
  return r;
}

// Rows of the exact pol map (weight applied by the caller) into z (r × dim).
void pol_exact_rows(const KernelParams& p, const MatrixCRef& X, double scale, MatrixRef z) {
  const int N = p.dof;
  const std::vector<int> act = active_joints(p);
  const int na = static_cast<int>(act.size());
  const Index r = X.rows();
  const double sigma = p.sigma;
  const double C = pol_constant(p);
  const double inv = 1.0 / std::sqrt(1.0 + sigma);
  const double rs = std::sqrt(sigma);
  Matrix t3 = Matrix::Ones(r, 1);
  Matrix t6 = Matrix::Ones(r, 1);
  Matrix u(r, 3), s6(r, 6);
  for (int j : act) {
    u.col(0) = X.col(j).array().cos() * inv;
    u.col(1) = X.col(j).array().sin() * inv;
    u.col(2).setConstant(rs * inv);
    const double r2 = std::sqrt(2.0);
    s6.col(0) = u.col(0).cwiseAbs2();
    s6.col(1) = u.col(1).cwiseAbs2();
    s6.col(2) = u.col(2).cwiseAbs2();
    s6.col(3) = r2 * u.col(0).cwiseProduct(u.col(1));
    s6.col(4) = r2 * u.col(0).cwiseProduct(u.col(2));
    s6.col(5) = r2 * u.col(1).cwiseProduct(u.col(2));
    Matrix n3(r, t3.cols() * 3);
    for (Index a = 0; a < t3.cols(); ++a) {
      for (Index b = 0; b < 3; ++b) n3.col(a * 3 + b) = t3.col(a).cwiseProduct(u.col(b));
    }
    t3.swap(n3);
    Matrix n6(r, t6.cols() * 6);
    for (Index a = 0; a < t6.cols(); ++a) {
      for (Index b = 0; b < 6; ++b) n6.col(a * 6 + b) = t6.col(a).cwiseProduct(s6.col(b));
    }
    t6.swap(n6);
  }
  const Index d3 = ipow(3, na), d6 = ipow(6, na);
  const Index dpsi = d6 + d3 + 1;
  Matrix psi(r, dpsi);
  psi.leftCols(d6) = t6;
  psi.middleCols(d6, d3) = std::sqrt(2.0 * (1.0 - C)) * t3;
  psi.col(dpsi - 1).setConstant(1.0 - C);
  const Matrix a = av_features(X, N);
  for (Index i = 0; i < a.cols(); ++i) {
    for (Index b = 0; b < dpsi; ++b) z.col(i * dpsi + b) = scale * a.col(i).cwiseProduct(psi.col(b));
  }
  // Φ₀: ⊗u without its all-√σ component, which is the last one.
  z.rightCols(d3 - 1) = scale * t3.leftCols(d3 - 1);
}

// One joint's frequency from the normalised spectral measure of
// (cos Δ + σ)/(1 + σ): 0 w.p. σ/(1+σ), ±1 w.p. 1/(2(1+σ)) each.
double draw_unit_frequency(Rng& rng, double p0) {
  const double v = rng.uniform();
  if (v < p0) return 0.0;
  return (rng.next_u64() >> 63) != 0 ? 1.0 : -1.0;
}

// ω ~ p̃ (the measure of k_σ − 1 normalised: ω ≠ 0) by rejection.
void draw_nonzero(Rng& rng, double p0, int na, double* out) {
  for (;;) {
    bool any = false;
    for (int i = 0; i < na; ++i) {
      out[i] = draw_unit_frequency(rng, p0);
      any = any || out[i] != 0.0;
    }
    if (any) return;
  }
}

// `av_mean_square`: the mean over the training rows of ‖a‖², a = av_features.
void make_pol_block(FeatureMap& map, const KernelParams& p, double av_mean_square, Index pairs, double weight,
                    PolFeatures mode, std::uint64_t seed) {
  const int na = active_count(p);
  const Index exact_dim = pol_exact_dimension(p.dof, na);
  if (mode == PolFeatures::Exact || (mode == PolFeatures::Auto && exact_dim <= kPolExactMaxDimension)) {
    if (exact_dim > (Index{1} << 20)) {
      throw_invalid("pol features", "an exact map of at most 2^20 features", std::to_string(exact_dim));
    }
    map.pol_exact = true;
    map.pol_exact_scale = std::sqrt(weight);
    return;
  }
  if (pairs < 2) throw_invalid("pol random features", ">= 4 features (2 pairs)", std::to_string(2 * pairs));
  const double C = pol_constant(p);
  const Index p_av = p.dof + p.dof * (p.dof + 1) / 2;  // columns of a
  const double s1 = av_mean_square * (2.0 - C) * (2.0 - C);
  const double s2 = 1.0 - C;
  Index r2 = na == 0 ? 0 : std::llround(static_cast<double>(pairs) * s2 / (s1 + s2));
  if (na > 0) r2 = std::clamp<Index>(r2, 1, pairs - 1);
  const Index r1 = pairs - r2;
  const double p0 = p.sigma / (1.0 + p.sigma);
  const double pzero = 1.0 / (2.0 - C);  // mass of the "+1" atom of k_σ's measure, normalised
  Rng rng(seed, kProductStream);
  map.pol_product_frequencies = Matrix::Zero(na, r1);
  std::vector<double> w(static_cast<std::size_t>(std::max(na, 1)));
  for (Index k = 0; k < r1; ++k) {
    for (int twice = 0; twice < 2; ++twice) {
      if (na == 0 || rng.uniform() < pzero) continue;  // the atom at ω = 0
      draw_nonzero(rng, p0, na, w.data());
      for (int i = 0; i < na; ++i) map.pol_product_frequencies(i, k) += w[static_cast<std::size_t>(i)];
    }
  }
  Rng signs(seed, kSignStream);
  map.pol_product_signs.resize(p_av, r1);
  for (Index k = 0; k < r1; ++k) {
    for (Index i = 0; i < p_av; ++i) map.pol_product_signs(i, k) = (signs.next_u64() >> 63) != 0 ? 1.0 : -1.0;
  }
  map.pol_product_scale = (2.0 - C) * std::sqrt(weight / static_cast<double>(r1));
  if (r2 > 0) {
    Rng ang(seed, kAngleStream);
    map.pol_angle_frequencies.resize(na, r2);
    for (Index k = 0; k < r2; ++k) {
      draw_nonzero(ang, p0, na, w.data());
      for (int i = 0; i < na; ++i) map.pol_angle_frequencies(i, k) = w[static_cast<std::size_t>(i)];
    }
    map.pol_angle_scale = std::sqrt(weight * (1.0 - C) / static_cast<double>(r2));
  }
}

void make_gaussian_block(FeatureMap& map, const Kernel& gaussian, double sigma, Index pairs, double weight,
                         std::uint64_t seed) {
  const Index d = gaussian.feature_count();
  Rng rng(seed, kGaussianStream);
  map.gaussian_frequencies.resize(d, pairs);
  const double s = 1.0 / std::sqrt(sigma);
  for (Index k = 0; k < pairs; ++k) {
    for (Index f = 0; f < d; ++f) map.gaussian_frequencies(f, k) = s * rng.normal();
  }
  map.gaussian_scale = std::sqrt(weight / static_cast<double>(pairs));
}

// The kernel whose features feed the Gaussian block.
Kernel gaussian_kernel(const KernelParams& p) {
  if (p.inputs > 0) return RbfKernel::general(p.inputs, p.sigma);  // rbf on general inputs
  JointSelection joints(p.dof, p.ignore_q);
  if (p.type == KernelType::Rbf) return RbfKernel(p.dof, p.sigma, joints);
  if (p.type == KernelType::Rbfs) return RbfsKernel(p.dof, p.sigma, joints);
  return RbfsKernel(p.dof, p.sigma_rbfs, joints);
}

Index block_rows_for(Index rows_option, Index dim) {
  return rows_option > 0 ? rows_option : detail::default_block_rows(dim);
}

// The raw input columns of a kernel's rows: 3N, or d on general inputs.
Index input_columns(const KernelParams& p) { return p.inputs > 0 ? p.inputs : 3 * static_cast<Index>(p.dof); }

void check_input_columns(const MatrixCRef& X, const KernelParams& p) {
  if (X.cols() != input_columns(p)) {
    throw_invalid("input columns", p.inputs > 0 ? std::to_string(p.inputs) : "3N = " + std::to_string(3 * p.dof),
                  std::to_string(X.cols()));
  }
}

// This rank's rows (any number, 0 included) and the whole set (≥ 1 row).
void check_fit_data(const distributed::Partition& rows, const MatrixCRef& X, const MatrixCRef& targets,
                    const KernelParams& p) {
  rows.comm->run([&] {
    if (rows.total < 1) throw_invalid("training set", ">= 1 sample", "0");
    if (X.rows() != rows.count) throw_invalid("training rows", std::to_string(rows.count), std::to_string(X.rows()));
    check_input_columns(X, p);
    if (targets.rows() != X.rows()) {
      throw_invalid("targets rows", std::to_string(X.rows()), std::to_string(targets.rows()));
    }
    if (targets.cols() < 1) throw_invalid("targets columns", ">= 1", "0");
    if (!targets.allFinite()) throw_invalid("targets", "finite values", "NaN or Inf");
    if (!X.allFinite()) throw_invalid("inputs", "finite values", "NaN or Inf");
  });
}

// The mean over all training rows of ‖a‖² (a = av_features), which splits the
// randomised pol map between its terms; summed in blocks of rows on each
// rank, then over the ranks (rank order).
double av_mean_square(const distributed::Partition& rows, const MatrixCRef& train, int dof) {
  constexpr Index kBlock = 4096;
  double sum = 0.0;
  rows.comm->run([&] {
    for (Index r0 = 0; r0 < train.rows(); r0 += kBlock) {
      const Index r = std::min(kBlock, train.rows() - r0);
      sum += av_features(train.middleRows(r0, r), dof).rowwise().squaredNorm().sum();
    }
  });
  rows.comm->sum(&sum, 1);
  return sum / static_cast<double>(rows.total);
}

// Streams this rank's rows' features into `ridge` (with fold ids when
// `folds` is not null) and sums the parts over the ranks: one collective call.
void accumulate_features(const distributed::Partition& rows, const FeatureMap& map, const MatrixCRef& X,
                         const MatrixCRef& targets, const int* folds, Index block_option, detail::FeatureRidge& ridge) {
  const Index D = map.dimension();
  const Index block = block_rows_for(block_option, D);
  rows.comm->run([&] {
    Matrix z;
    for (Index r0 = 0; r0 < X.rows(); r0 += block) {
      const Index r = std::min(block, X.rows() - r0);
      z.resize(r, D);
      evaluate_features(map, X.middleRows(r0, r), z);
      if (folds != nullptr) {
        ridge.add(z, targets.middleRows(r0, r), folds + r0);
      } else {
        ridge.add(z, targets.middleRows(r0, r));
      }
      detail::progress_step(r0 + r, X.rows());
    }
  });
  ridge.sum_over(*rows.comm);
}

}  // namespace

const char* to_string(PolFeatures mode) {
  switch (mode) {
    case PolFeatures::Auto: return "auto";
    case PolFeatures::Exact: return "exact";
    case PolFeatures::Random: return "random";
  }
  return "unknown";
}

PolFeatures parse_pol_features(std::string_view name) {
  for (auto m : {PolFeatures::Auto, PolFeatures::Exact, PolFeatures::Random}) {
    if (name == to_string(m)) return m;
  }
  throw_invalid("pol features", "one of auto, exact, random", "'" + std::string(name) + "'");
}

Index pol_exact_dimension(int dof, int active) {
  const Index p = dof + static_cast<Index>(dof) * (dof + 1) / 2;
  const Index d3 = ipow(3, active);
  return p * (ipow(6, active) + d3 + 1) + d3 - 1;
}

bool RandomFeatureOptions::is_valid(std::string* why) const {
  if (features < 2 || features % 2 != 0) {
    if (why != nullptr) *why = "features: expected an even count >= 2 (cos/sin pairs), got " + std::to_string(features);
    return false;
  }
  if (block_rows < 0) {
    if (why != nullptr) *why = "block_rows: expected >= 0 (0 = automatic), got " + std::to_string(block_rows);
    return false;
  }
  return true;
}

void RandomFeatureOptions::validate() const { throw_unless_valid(*this); }

Index FeatureMap::dimension() const {
  Index d = 2 * gaussian_frequencies.cols() + 2 * pol_product_frequencies.cols() + 2 * pol_angle_frequencies.cols();
  if (pol_exact) d += pol_exact_dimension(kernel.dof, active_count(kernel));
  return d;
}

void FeatureMap::validate() const {
  const Kernel k(kernel);  // validates the parameters
  const bool has_pol = kernel.type == KernelType::Pol || kernel.type == KernelType::Mkl;
  const bool has_gauss = kernel.type != KernelType::Pol;
  const int na = active_count(kernel);
  const Index p = kernel.dof + static_cast<Index>(kernel.dof) * (kernel.dof + 1) / 2;
  auto bad = [](const std::string& what, const std::string& want, const std::string& got) {
    throw_invalid("feature map " + what, want, got);
  };
  if (gaussian_frequencies.cols() > 0) {
    if (!has_gauss) bad("Gaussian block", "none for pol", std::to_string(gaussian_frequencies.cols()) + " pairs");
    const Index d = gaussian_kernel(kernel).feature_count();
    if (gaussian_frequencies.rows() != d) bad("Gaussian frequencies rows", std::to_string(d), std::to_string(gaussian_frequencies.rows()));
  }
  if ((pol_exact || pol_product_frequencies.cols() > 0 || pol_angle_frequencies.cols() > 0) && !has_pol) {
    bad("pol block", "none for " + std::string(to_string(kernel.type)), "present");
  }
  // (Checked before dimension(): 6^{N_a} overflows for large N_a.)
  if (pol_exact && (na > 7 || pol_exact_dimension(kernel.dof, na) > (Index{1} << 20))) {
    bad("exact pol block", "at most 2^20 features (N_a <= 7)", "N = " + std::to_string(kernel.dof) + ", N_a = " + std::to_string(na));
  }
  if (pol_exact && (pol_product_frequencies.cols() > 0 || pol_angle_frequencies.cols() > 0)) {
    bad("pol block", "exact or random", "both");
  }
  if (pol_product_frequencies.cols() > 0 &&
      (pol_product_frequencies.rows() != na || pol_product_signs.rows() != p ||
       pol_product_signs.cols() != pol_product_frequencies.cols())) {
    bad("pol product block", std::to_string(na) + " x R and " + std::to_string(p) + " x R",
        std::to_string(pol_product_frequencies.rows()) + " x " + std::to_string(pol_product_frequencies.cols()) + " and " +
            std::to_string(pol_product_signs.rows()) + " x " + std::to_string(pol_product_signs.cols()));
  }
  if (pol_angle_frequencies.cols() > 0 && pol_angle_frequencies.rows() != na) {
    bad("pol angle frequencies rows", std::to_string(na), std::to_string(pol_angle_frequencies.rows()));
  }
  if (dimension() < 1) bad("dimension", ">= 1", "0");
  for (double v : {gaussian_scale, pol_exact_scale, pol_product_scale, pol_angle_scale}) {
    if (!std::isfinite(v) || v < 0.0) bad("scale", "a finite value >= 0", format_value(v));
  }
  if (!gaussian_frequencies.allFinite() || !pol_product_frequencies.allFinite() || !pol_product_signs.allFinite() ||
      !pol_angle_frequencies.allFinite()) {
    bad("parameters", "finite values", "NaN or Inf");
  }
}

namespace {

// The map of `kernel` given the training rows' mean ‖a‖² (`av`).
FeatureMap make_feature_map_from(const Kernel& kernel, double av, const RandomFeatureOptions& options) {
  const KernelParams p = kernel.params();
  // The frequency matrices hold at most 4N + 2 rows per feature pair.
  require_memory("random features (D = " + std::to_string(options.features) + ")",
                 8.0 * static_cast<double>(4 * p.dof + 2) * static_cast<double>(options.features));
  FeatureMap map;
  map.kernel = p;
  const Index pairs = pairs_of(options.features);
  switch (p.type) {
    case KernelType::Rbf:
    case KernelType::Rbfs: make_gaussian_block(map, gaussian_kernel(p), p.sigma, pairs, 1.0, options.seed); break;
    case KernelType::Pol: make_pol_block(map, p, av, pairs, 1.0, options.pol, options.seed); break;
    case KernelType::Mkl: {
      const double wp = p.delta * p.trace_scale;
      const double wr = 1.0 - p.delta;
      const int na = active_count(p);
      const bool exact = options.pol == PolFeatures::Exact ||
                         (options.pol == PolFeatures::Auto && pol_exact_dimension(p.dof, na) <= kPolExactMaxDimension);
      Index pol_pairs = 0;
      Index rbf_pairs = pairs;
      if (wp > 0.0 && !exact) {
        pol_pairs = wr > 0.0 ? std::llround(static_cast<double>(pairs) * p.delta) : pairs;
        pol_pairs = std::max<Index>(pol_pairs, 2);
        rbf_pairs = pairs - pol_pairs;
        if (wr > 0.0 && rbf_pairs < 1) {
          throw_invalid("features", ">= 6 for mkl with random pol features", std::to_string(options.features));
        }
      }
      if (wr > 0.0 && rbf_pairs > 0) make_gaussian_block(map, gaussian_kernel(p), p.sigma_rbfs, rbf_pairs, wr, options.seed);
      if (wp > 0.0) make_pol_block(map, p, av, pol_pairs, wp, options.pol, options.seed);
      break;
    }
  }
  map.validate();
  return map;
}

}  // namespace

FeatureMap make_feature_map(const distributed::Partition& rows, const Kernel& kernel, const MatrixCRef& train,
                            const RandomFeatureOptions& options) {
  const KernelParams p = kernel.params();
  rows.comm->run([&] {
    options.validate();
    if (rows.total < 1 || train.rows() != rows.count || train.cols() != input_columns(p)) {
      throw_invalid("training inputs", "n >= 1 rows of " + std::to_string(input_columns(p)) + " columns",
                    std::to_string(rows.total) + " x " + std::to_string(train.cols()));
    }
  });
  const bool has_pol = p.type == KernelType::Pol || p.type == KernelType::Mkl;
  const double av = has_pol ? av_mean_square(rows, train, p.dof) : 0.0;
  FeatureMap map;
  rows.comm->run([&] { map = make_feature_map_from(kernel, av, options); });
  return map;
}

FeatureMap make_feature_map(const Kernel& kernel, const MatrixCRef& train, const RandomFeatureOptions& options) {
  return make_feature_map(distributed::Partition::local(train.rows()), kernel, train, options);
}

void evaluate_features(const FeatureMap& map, const MatrixCRef& X, MatrixRef Z) {
  const KernelParams& p = map.kernel;
  const Index n = X.rows();
  const Index D = map.dimension();
  check_input_columns(X, p);
  if (Z.rows() != n || Z.cols() != D) {
    throw_invalid("feature matrix", std::to_string(n) + " x " + std::to_string(D),
                  std::to_string(Z.rows()) + " x " + std::to_string(Z.cols()));
  }
  if (!X.allFinite()) throw_invalid("inputs", "finite values", "NaN or Inf");
  const std::vector<int> act = active_joints(p);
  const Index rg = map.gaussian_frequencies.cols();
  const Index r1 = map.pol_product_frequencies.cols();
  const Index r2 = map.pol_angle_frequencies.cols();
  const Index dexact = map.pol_exact ? pol_exact_dimension(p.dof, static_cast<int>(act.size())) : 0;
  const Kernel gk = gaussian_kernel(p.type == KernelType::Pol ? KernelParams{KernelType::Rbfs, p.dof, 1.0, 1.0, 0.5, 1.0, p.ignore_q, 0} : p);
  const Index tasks = (n + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(dynamic, 1) if (tasks > 1)
  for (Index t = 0; t < tasks; ++t) {
    const Index r0 = t * kChunk;
    const Index r = std::min(kChunk, n - r0);
    const auto x = X.middleRows(r0, r);
    auto z = Z.middleRows(r0, r);
    Matrix arg, proj, cm, sm;
    Index col = 0;
    if (rg > 0) {
      const PointSet phi = gk.prepare(x);
      project(phi.features, map.gaussian_frequencies, arg);
      sincos_matrix(arg, map.gaussian_scale, cm, sm);
      z.middleCols(col, rg) = cm;
      z.middleCols(col + rg, rg) = sm;
      col += 2 * rg;
    }
    if (dexact > 0) {
      pol_exact_rows(p, x, map.pol_exact_scale, z.middleCols(col, dexact));
      col += dexact;
    }
    if (r1 > 0 || r2 > 0) {
      Matrix q(r, static_cast<Index>(act.size()));
      for (std::size_t i = 0; i < act.size(); ++i) q.col(static_cast<Index>(i)) = x.col(act[i]);
      if (r1 > 0) {
        project(q, map.pol_product_frequencies, arg);
        project(av_features(x, p.dof), map.pol_product_signs, proj);
        sincos_matrix(arg, map.pol_product_scale, cm, sm);
        z.middleCols(col, r1) = cm.cwiseProduct(proj);
        z.middleCols(col + r1, r1) = sm.cwiseProduct(proj);
        col += 2 * r1;
      }
      if (r2 > 0) {
        project(q, map.pol_angle_frequencies, arg);
        sincos_matrix(arg, map.pol_angle_scale, cm, sm);
        z.middleCols(col, r2) = cm;
        z.middleCols(col + r2, r2) = sm;
      }
    }
  }
}

Matrix evaluate_features(const FeatureMap& map, const MatrixCRef& X) {
  Matrix Z(X.rows(), map.dimension());
  evaluate_features(map, X, Z);
  return Z;
}

RandomFeatureFit fit_random_features(const distributed::Partition& rows, const Kernel& kernel, const MatrixCRef& X,
                                     const MatrixCRef& targets, const std::vector<double>& lambda,
                                     const RandomFeatureOptions& options) {
  rows.validate();
  rows.comm->run([&] { options.validate(); });
  check_fit_data(rows, X, targets, kernel.params());
  std::vector<double> lam;
  rows.comm->run([&] { lam = expand_lambda(lambda, targets.cols()); });
  RandomFeatureFit fit;
  fit.map = make_feature_map(rows, kernel, X, options);
  detail::FeatureRidge ridge(fit.map.dimension(), targets.cols());
  accumulate_features(rows, fit.map, X, targets, nullptr, options.block_rows, ridge);
  // Replicated: the same on every rank.
  detail::FeatureRidge::Solution sol =
      ridge.solve(lam, *rows.comm, std::numeric_limits<Index>::max(), options.keep_variance);
  fit.status = sol.status;
  fit.message = sol.message;
  if (sol.status == Status::Successful) {
    fit.target_quadratic = ridge.target_quadratic(sol, lam);
    fit.weights = std::move(sol.w);
    fit.variance = std::move(sol.factors);
  }
  return fit;
}

RandomFeatureFit fit_random_features(const Kernel& kernel, const MatrixCRef& X, const MatrixCRef& targets,
                                     const std::vector<double>& lambda, const RandomFeatureOptions& options) {
  return fit_random_features(distributed::Partition::local(X.rows()), kernel, X, targets, lambda, options);
}

RandomFeatureCvErrors random_feature_cv_errors(const distributed::Partition& rows, const Kernel& kernel,
                                               const MatrixCRef& X, const MatrixCRef& targets,
                                               const std::vector<int>& folds, const std::vector<double>& lambdas,
                                               const RandomFeatureOptions& options) {
  rows.validate();
  rows.comm->run([&] { options.validate(); });
  check_fit_data(rows, X, targets, kernel.params());
  rows.comm->run([&] {
    if (lambdas.empty()) throw_invalid("lambdas", ">= 1 value", "none");
    expand_lambda(lambdas, static_cast<Index>(lambdas.size()));
  });
  const int F = detail::check_folds(rows, folds);
  RandomFeatureCvErrors out;
  out.map = make_feature_map(rows, kernel, X, options);
  detail::FeatureRidge ridge(out.map.dimension(), targets.cols(), F);
  accumulate_features(rows, out.map, X, targets, folds.data(), options.block_rows, ridge);
  out.mse = ridge.cv_errors(lambdas, &out.failures, *rows.comm);
  out.mean_mse = Matrix::Zero(static_cast<Index>(lambdas.size()), targets.cols());
  for (int h = 0; h < F; ++h) out.mean_mse += static_cast<double>(ridge.count(h)) * out.mse[static_cast<std::size_t>(h)];
  out.mean_mse /= static_cast<double>(rows.total);
  out.status = Status::Successful;
  if (out.failures > 0) out.message = std::to_string(out.failures) + " (fold, lambda) systems were not positive definite";
  return out;
}

RandomFeatureCvErrors random_feature_cv_errors(const Kernel& kernel, const MatrixCRef& X, const MatrixCRef& targets,
                                               const std::vector<int>& folds, const std::vector<double>& lambdas,
                                               const RandomFeatureOptions& options) {
  return random_feature_cv_errors(distributed::Partition::local(X.rows()), kernel, X, targets, folds, lambdas,
                                  options);
}

double feature_kernel_error(const FeatureMap& map, const MatrixCRef& sample) {
  const Kernel k(map.kernel);
  const Matrix K = gram_symmetric(k, k.prepare(sample));
  const Matrix Z = evaluate_features(map, sample);
  return (K - Z * Z.transpose()).norm() / K.norm();
}

}  // namespace dynkern
