#pragma once
/// \file
/// Real-time prediction: `Predictor` evaluates a fitted `Model` on one sample
/// at a time with no heap allocation, no locks, no exceptions and no OpenMP,
/// in a time bounded by the model's size — usable from a 1 kHz control loop.
///
///     dynkern::Predictor predictor(dynkern::load_model("arm.dkm"));  // set-up: allocates
///     double x[21], tau[7];                                           // N = 7: x = (q, q̇, q̈)
///     for (;;) {                                                      // control loop
///       read_state(x);
///       if (predictor.predict(x, tau) != dynkern::Status::Successful) use_fallback(tau);
///     }
///
/// docs/api.md ("Real-time prediction") describes the guarantees and
/// docs/performance.md ("Real-time prediction") the measured latency.

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/types.hpp"
#include "dynkern/model/model.hpp"

namespace dynkern {

namespace detail {
class PredictorPart;
}  // namespace detail

/// One-sample predictor of a `Model` for real-time use.
///
/// Construction copies and prepares everything prediction needs (the
/// prepared expansion centres, padded to whole SIMD blocks; the coefficients;
/// the feature maps, transposed for the one-sample path; the scalings) and
/// allocates all scratch memory up front, so the predictor does not refer to
/// the model afterwards. `predict` then:
/// - performs no heap allocation and takes no lock (tested with counting
///   replacements of `operator new`, `malloc` and `pthread_mutex_lock`);
/// - throws nothing (`noexcept`) and never enters OpenMP or BLAS: it runs on
///   the calling thread alone, whatever `set_num_threads` says;
/// - runs a fixed sequence of loops whose lengths depend only on the model
///   (m centres and D features over all parts): O(m·N + D·N) time per sample,
///   the same for every input value (up to the data-dependent cost of
///   `std::cos`/`std::sin` and of subnormal arithmetic). A sparse + low-rank
///   part adds a scan of its n training points and work for each of the s
///   neighbours found within the taper radius: O(n·N + s·(m + N)), s ≤ n
///   depending on the input (at most O(n·m)).
///
/// The results agree with `Model::predict` on the same rows to rounding
/// (relative 1e-12 of the sum of the absolute terms; the one-sample path sums
/// in another order). Deterministic: the same input gives the same bits on
/// every call.
///
/// Not thread-safe: `predict` writes the predictor's scratch memory. Give
/// each thread its own `Predictor` (construction is cheap next to fitting:
/// O(m·N) copies).
class Predictor {
 public:
  /// Prepares a predictor for `model`, which must be finalized (`Model::finalize`,
  /// as `fit_model` and `load_model` leave it). Throws `InvalidArgument` if
  /// the model's structure is invalid. Allocates O(m·N + D·N) doubles, and
  /// with `with_variance` (when the model has its variance, `Model::has_variance`)
  /// a copy of the variance factors: about m²/2 doubles per triangular factor
  /// (docs/uncertainty.md has the sizes).
  explicit Predictor(const Model& model, bool with_variance = true);
  ~Predictor();
  /// Move-only (the scratch memory moves with it; no allocation).
  Predictor(Predictor&&) noexcept;
  /// Move-only.
  Predictor& operator=(Predictor&&) noexcept;
  Predictor(const Predictor&) = delete;
  Predictor& operator=(const Predictor&) = delete;

  /// N, the robot's degrees of freedom.
  int dof() const noexcept { return dof_; }
  /// 3N, the number of input values of one sample (d on general data).
  Index input_size() const noexcept { return inputs_; }

  /// Predicts the N joint torques of one sample. `x` points to 3N values
  /// (q₁…q_N in rad, q̇₁…q̇_N in rad/s, q̈₁…q̈_N in rad/s², the column order of
  /// a data set), `tau` to N writable values. Returns
  /// - `Status::Successful`: `tau` holds the prediction (all finite);
  /// - `Status::InvalidInput`: a null pointer, or an input value that is NaN
  ///   or infinite — `tau` is not written;
  /// - `Status::NumericalIssue`: the model's output overflowed for this input
  ///   (e.g. |q̇| ≈ 1e150 in a pol kernel) — `tau` is not written.
  /// No allocation, no lock, no exception, no OpenMP; O(m·N + D·N).
  Status predict(const double* x, double* tau) noexcept;

  /// As above with sizes checked: `Status::InvalidInput` unless `x` has 3N
  /// and `tau` N entries.
  Status predict(std::span<const double> x, std::span<double> tau) noexcept;

  /// Whether `predict` with a standard deviation is available: built with
  /// `with_variance` from a model that has its variance.
  bool has_variance() const noexcept { return variance_; }

  /// As `predict`, and `std` (N writable values) receives each joint's
  /// standard deviation in torque units: latent √v(x) or predictive
  /// √(v(x) + s²λ) (SPEC §8; equal to `Model::predict_with_std` on the same
  /// row to rounding). Returns as `predict`, and
  /// - `Status::NotComputed`: the predictor has no variance (`has_variance`)
  ///   — nothing is written;
  /// - `Status::NumericalIssue` also when a latent variance is below
  ///   −1e-12·s²k(x,x) (a numerical failure, not rounding) — nothing is written.
  /// No allocation, no lock, no exception, no OpenMP. Time on top of `predict`:
  /// a triangular solve with each stored factor, O(n²/2) per distinct λ for an
  /// exact part (memory-bound: about 100 MB read per sample at n = 5000),
  /// O(m²/2·(1 + L)) for Nyström, O(D²/2·L) for random features, and
  /// O(m² + L·(nnz(L_A) + n·m)) for sparse + low-rank; measured in
  /// docs/uncertainty.md ("Latency").
  Status predict(const double* x, double* tau, double* std, Uncertainty kind = Uncertainty::Predictive) noexcept;

  /// As above with sizes checked: `Status::InvalidInput` unless `x` has `input_size()`
  /// and `tau` and `std` N entries.
  Status predict(std::span<const double> x, std::span<double> tau, std::span<double> std,
                 Uncertainty kind = Uncertainty::Predictive) noexcept;

  /// Number of expansion centres over all parts (after padding: a multiple of
  /// the SIMD block per part).
  Index centre_count() const noexcept { return centres_; }
  /// Number of random/explicit features over all feature parts.
  Index feature_count() const noexcept { return features_; }
  /// Number of stored training points over all sparse + low-rank parts.
  Index sample_count() const noexcept { return samples_; }
  /// Bytes of memory the predictor holds (model copies and scratch).
  std::size_t memory_bytes() const noexcept { return bytes_; }

 private:
  int dof_ = 0;
  Index inputs_ = 0;
  Index centres_ = 0;
  Index features_ = 0;
  Index samples_ = 0;
  std::size_t bytes_ = 0;
  bool variance_ = false;
  Vector divisor_;      ///< input scaling (empty: identity)
  Vector offset_;       ///< target scaling (empty: identity)
  Vector scale_;
  Vector x_;            ///< the scaled input (3N)
  Vector f_;            ///< the parts' outputs before target scaling (N)
  Vector latent_;       ///< the parts' latent variances, standardised units (N)
  Vector prior_;        ///< their prior variances (N)
  Vector noise_;        ///< the noise variance s²λ in torque units² (N)

  Status scale_input(const double* x) noexcept;
  std::vector<std::unique_ptr<detail::PredictorPart>> parts_;
};

}  // namespace dynkern
