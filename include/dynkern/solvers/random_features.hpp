#pragma once
/// \file
/// Random-feature (and explicit-feature) kernel ridge regression (SPEC §6):
/// a map z: R^{3N} → R^D with ⟨z(x), z(y)⟩ ≈ k(x, y), and ridge regression
/// in that space, f(x) = z(x)ᵀw with w = (ZᵀZ + λI)⁻¹ZᵀY (the same λ
/// convention as exact KRR: KRR with the kernel zᵀz).
///
/// The estimators (docs/solvers.md, "Random features"):
/// - rbf, rbfs: random Fourier features (Rahimi & Recht 2007) in cos/sin pairs,
///   z = [cos(φW), sin(φW)]/√P with the P = D/2 columns of W drawn from
///   N(0, I/σ) (the spectral density of exp(−‖u‖²/(2σ))); φ is the raw
///   input (rbf) or (cos q, sin q, q̇, q̈) (rbfs). Unbiased; each entry of
///   zᵀz is the mean of P terms cos ωᵀ(φ − φ'), so its variance is
///   (1 − k²)²/(2P) ≤ 1/(2P) (Gaussian kernels: k(2u) = k(u)⁴).
/// - pol, exact: k_pol's explicit finite feature map (SPEC §2), of dimension
///   p·(6^{N_a} + 3^{N_a} + 1) + 3^{N_a} − 1 with p = N + N(N+1)/2 and N_a the
///   used joint angles: ⟨z, z'⟩ = k_pol up to rounding. Used when that
///   dimension is at most 4096 (N ≤ 3; N = 4 with one angle ignored).
/// - pol, random: k_σ = Π_i (cos Δ_i + σ)/(1 + σ) − C + 1 with C = (σ/(1+σ))^{N_a}
///   is a shift-invariant kernel on the torus whose spectral measure puts
///   mass σ/(1+σ) on ω_i = 0 and 1/(2(1+σ)) on ω_i = ±1 per joint — exactly
///   the interaction-order weights: a term of order |T| (|T| joints with
///   ω_i ≠ 0) has weight σ^{N_a−|T|}/(1+σ)^{N_a}. So k_σ − 1 = (1 − C)·E[cos ωᵀΔ]
///   over ω ≠ 0, and k_σ² = (2 − C)²·E[cos (ω₁ + ω₂)ᵀΔ] with ω₁, ω₂ drawn
///   from the measure of k_σ normalised (mass 1/(2 − C) at 0). The velocity
///   and acceleration factor A + V² = ⟨a, a'⟩ has the exact features
///   a = (q̈/√N, q̇⊗q̇/N) (symmetric packing), combined with each frequency by
///   a Rademacher projection gᵀa (E[ggᵀ] = I). Then
///   k_pol = ⟨a,a'⟩·k_σ² + (k_σ − 1) is estimated without bias by R₁ product
///   features (2−C)·√(1/R₁)·gᵀa·[cos νᵀq, sin νᵀq] and R₂ angle features
///   √((1−C)/R₂)·[cos ωᵀq, sin ωᵀq], the pairs split in proportion to the two
///   terms' mean diagonals on the training set. Variance per entry
///   ≤ 3(2−C)⁴‖a‖²‖a'‖²/R₁ + (1−C)²/R₂.
/// - mkl: z = [√(δ·s)·z_pol, √(1−δ)·z_rbfs] with the trace scale s, so
///   ⟨z, z'⟩ estimates k_mkl; the pairs are split δ : 1 − δ (s·mean diag K_pol = 1
///   = mean diag K_rbfs), and with pol's exact map rbfs gets all D features.
///
/// All randomness comes from dynkern's RNG; fits are bitwise reproducible at
/// every thread count.

#include <cstdint>
#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/distributed/communicator.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/solvers/variance.hpp"

namespace dynkern {

/// Which feature map pol (and mkl's pol part) uses.
enum class PolFeatures {
  Auto,    ///< exact when its dimension is ≤ `kPolExactMaxDimension`, else random
  Exact,   ///< always the exact map (throws if larger than 2^20 features)
  Random,  ///< always the randomised map
};

/// "auto", "exact" or "random".
const char* to_string(PolFeatures mode);
/// Parses a mode name; throws `InvalidArgument` naming the accepted names.
PolFeatures parse_pol_features(std::string_view name);

/// Largest exact pol feature dimension `PolFeatures::Auto` accepts.
inline constexpr Index kPolExactMaxDimension = 4096;

/// Dimension of pol's exact feature map with N = `dof` joints of which
/// `active` angles are used: p·(6^a + 3^a + 1) + 3^a − 1, p = N + N(N+1)/2.
Index pol_exact_dimension(int dof, int active);

/// Options of the random-feature solver.
struct RandomFeatureOptions {
  /// Feature count D (even, ≥ 2; cos/sin pairs). The exact pol map has its
  /// own dimension whatever D is (mkl: D then goes to the rbfs part).
  Index features = 1000;
  /// Seed of the random frequencies and signs.
  std::uint64_t seed = 0;
  PolFeatures pol = PolFeatures::Auto;
  /// Rows per streamed block (0: about 16 MiB of Z per block).
  Index block_rows = 0;
  /// Keep R (R·Rᵀ = ZᵀZ + λI) per distinct λ in `RandomFeatureFit::variance`
  /// (D² doubles each) for the Bayesian linear-regression predictive variance.
  bool keep_variance = false;

  /// True when usable; otherwise false with the reason in `why`.
  bool is_valid(std::string* why) const;
  /// Throws `InvalidArgument` naming the first invalid option.
  void validate() const;
};

/// A feature map z with ⟨z(x), z(y)⟩ ≈ k(x, y): its kernel and the drawn
/// parameters of its blocks, laid out [Gaussian | pol exact | pol product |
/// pol angle] (absent blocks are empty). A value type stored in models.
struct FeatureMap {
  /// The approximated kernel (mkl: with its training trace scale).
  KernelParams kernel;
  /// Gaussian block: scale·[cos(φW), sin(φW)], W = these d_φ × P frequencies.
  Matrix gaussian_frequencies;
  double gaussian_scale = 0.0;
  /// Exact pol block, multiplied by `pol_exact_scale`.
  bool pol_exact = false;
  double pol_exact_scale = 0.0;
  /// Random pol product block: N_a × R₁ integer frequencies ν, p × R₁ signs g.
  Matrix pol_product_frequencies;
  Matrix pol_product_signs;
  double pol_product_scale = 0.0;
  /// Random pol angle block: N_a × R₂ integer frequencies ω.
  Matrix pol_angle_frequencies;
  double pol_angle_scale = 0.0;

  /// D, the number of features.
  Index dimension() const;
  /// Throws `InvalidArgument` when the blocks do not fit the kernel or hold
  /// non-finite values (used when reading model files).
  void validate() const;
};

/// Draws the feature map of `kernel` (mkl: fitted, i.e. with its trace
/// scale) with `options`. `train` (n × 3N raw inputs) sets the split of the
/// randomised pol map between its two terms (mean diagonals); other maps do
/// not look at it. O(D·d) draws + O(n·N²) for the split.
FeatureMap make_feature_map(const Kernel& kernel, const MatrixCRef& train, const RandomFeatureOptions& options);

/// z(x) for the rows of X (n × 3N raw inputs) into Z (n × D), in parallel over
/// fixed chunks of 256 rows (bitwise the same at every thread count).
/// O(n·D·d).
void evaluate_features(const FeatureMap& map, const MatrixCRef& X, MatrixRef Z);
/// As above, returning Z.
Matrix evaluate_features(const FeatureMap& map, const MatrixCRef& X);

/// Outcome of a random-feature fit.
struct RandomFeatureFit {
  Status status = Status::NotComputed;
  std::string message;
  FeatureMap map;
  Matrix weights;  ///< D × k (empty unless successful)
  /// yᵀ(ZZᵀ + λI)⁻¹y per output (NaN for λ = 0).
  Vector target_quadratic;
  /// With `RandomFeatureOptions::keep_variance`: R per λ (solvers/variance.hpp).
  VarianceFactors variance;
};

/// Draws the map and solves (ZᵀZ + λ_j I)w_j = ZᵀY_j for every column of
/// `targets` (n × k; `lambda` one value or one per column), accumulating
/// ZᵀZ (a symmetric rank update) and ZᵀY block by block: Z is never stored whole. Time
/// O(n·D·d + n·D²) + O(D³) per distinct λ; memory O(D² + block·D).
RandomFeatureFit fit_random_features(const Kernel& kernel, const MatrixCRef& X, const MatrixCRef& targets,
                                     const std::vector<double>& lambda, const RandomFeatureOptions& options = {});

/// Cross-validation errors of random-feature ridge, one pass over the data
/// (the same scheme and layout as `nystrom_cv_errors`).
struct RandomFeatureCvErrors {
  Status status = Status::NotComputed;
  std::string message;
  FeatureMap map;
  std::vector<Matrix> mse;  ///< mse[f](l, j)
  Matrix mean_mse;          ///< lambdas × outputs, weighted by fold size
  int failures = 0;
};

/// k-fold CV for every λ and output from one pass; `folds[i]` ∈ [0, F).
RandomFeatureCvErrors random_feature_cv_errors(const Kernel& kernel, const MatrixCRef& X, const MatrixCRef& targets,
                                               const std::vector<int>& folds, const std::vector<double>& lambdas,
                                               const RandomFeatureOptions& options = {});

// ---- distributed variants (docs/distributed.md) ----
// `X`, `targets` and `folds` hold this rank's rows of a training set spread
// over the ranks of rows.comm as `rows` says (a rank may hold none). The calls
// are collective and their results the same on every rank: the map is drawn
// from the seed alone (pol's random split from the mean of ‖a‖² over all
// rows, summed over the ranks), each rank streams its own rows' features in
// blocks, ZᵀZ and ZᵀY (per fold) are summed over the ranks in rank order —
// one collective sum per pass — and the D × D solves are replicated (the
// CV's (fold, λ) systems shared out over the ranks). With
// `Partition::local(n)` they are the single-process calls. Errors are
// agreed: every rank throws the lowest failing rank's.

/// `make_feature_map` over all rows of `rows`.
FeatureMap make_feature_map(const distributed::Partition& rows, const Kernel& kernel, const MatrixCRef& train,
                            const RandomFeatureOptions& options);

/// `fit_random_features` over all rows of `rows`.
RandomFeatureFit fit_random_features(const distributed::Partition& rows, const Kernel& kernel, const MatrixCRef& X,
                                     const MatrixCRef& targets, const std::vector<double>& lambda,
                                     const RandomFeatureOptions& options = {});

/// `random_feature_cv_errors` over all rows (`folds`: this rank's rows' fold ids).
RandomFeatureCvErrors random_feature_cv_errors(const distributed::Partition& rows, const Kernel& kernel,
                                               const MatrixCRef& X, const MatrixCRef& targets,
                                               const std::vector<int>& folds, const std::vector<double>& lambdas,
                                               const RandomFeatureOptions& options = {});

/// ‖K − ZZᵀ‖_F / ‖K‖_F over the rows of `sample` (s × 3N raw inputs), K from
/// the tile engine. O(s²·d + s²·D).
double feature_kernel_error(const FeatureMap& map, const MatrixCRef& sample);

}  // namespace dynkern
