#pragma once
// The predictive variance of the kernel part kinds (private; SPEC §8,
// docs/uncertainty.md): what they share — the checks of a part's
// `PartVariance`, its file record, the scatter of per-λ variances into the
// joints' columns, the dense batch formulas of the expansion and feature
// parts, and the allocation-free triangular solve of the real-time predictor.
// The sparse + low-rank formula is in parts/sparse_lowrank.cpp.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "dynkern/kernels/kernel.hpp"
#include "dynkern/model/parts.hpp"
#include "dynkern/tiles/gram.hpp"
#include "model/model_io_detail.hpp"
#include "model/part_traits.hpp"
#include "model/predictor_parts.hpp"

namespace dynkern::detail {

/// What a part kind's factors look like (solvers/variance.hpp's table).
struct VarianceShape {
  Index dim = 0;          ///< m, n or D: the size of every dense triangular factor
  bool prior = false;     ///< a prior factor L (Nyström, sparse + low-rank)
  Index sparse_n = 0;     ///< sparse + low-rank: n, the size of each sparse factor (0: none)
};

/// Validates `v` against the part (throws InvalidArgument naming `where`):
/// one s² per joint (≥ 0 or NaN) or none; when factors are stored, one per
/// distinct λ of the joints (λ values distinct), every dense factor dim × dim
/// lower triangular with a finite positive diagonal and finite entries, the
/// prior and the sparse factors as `shape` says. O(size of the factors).
void check_variance(const PartVariance& v, const std::vector<double>& lambda, const VarianceShape& shape,
                    const std::string& where);

/// The clip of a latent variance v with prior variance p (issue 17): v ≥ 0
/// stays, v ∈ [−1e-12·p, 0) is rounding and becomes 0; below, or not
/// finite, it is a numerical failure: returns false.
inline bool clip_latent_variance(double& v, double p) noexcept {
  if (!(std::abs(v) <= std::numeric_limits<double>::max())) return false;
  if (v >= 0.0) return true;
  if (v >= -1e-12 * p) {
    v = 0.0;
    return true;
  }
  return false;
}

/// For each joint c of the part: latent(r0 + i, joints[c]) = s²_c·u(i, l) with
/// l the factor index of λ_c, and prior(r0 + i, joints[c]) = s²_c·p(i).
void scatter_variance(const PartVariance& v, const std::vector<int>& joints, const std::vector<double>& lambda,
                      const Matrix& u, const Vector& p, Index r0, MatrixRef latent, MatrixRef prior);

/// The model file's record of `v` (format 2: "signal", and with factors
/// "lambdas", "dim", "prior", "factors", "sparse"; triangles packed).
json write_variance(const PartVariance& v, ArrayWriter& arrays);
/// Reads the record written by `write_variance` (the checks of
/// `check_variance` follow in `Model::finalize`).
PartVariance read_variance(const json& j, const std::string& field, const ArrayReader& arrays);

/// Batch variance of an expansion part (exact, or DTC with a prior factor):
/// latent and prior columns of its joints for the prepared test points.
/// Streams blocks of test rows; O(n_t·m·(d + m·(1 + L))).
void expansion_variance(const Kernel& kernel, const PointSet& centres, const PartVariance& v,
                        const std::vector<int>& joints, const std::vector<double>& lambda, const PointSet& test,
                        const TileOptions& tiles, MatrixRef latent, MatrixRef prior);

/// Batch variance of a feature part, λ‖R⁻¹z(x)‖², with prior ‖z(x)‖², for
/// the rows of Z (n_t × D) written from row r0 on.
void feature_variance(const PartVariance& v, const std::vector<int>& joints, const std::vector<double>& lambda,
                      const MatrixCRef& z, Index r0, MatrixRef latent, MatrixRef prior);

/// u(i, l) = k_i − ‖L⁻¹B_i‖² (no prior) or k_i − ‖L⁻¹B_i‖² + λ_l‖R_l⁻¹L⁻¹B_i‖²
/// (DTC) for the columns B_i of `b` (m × r): the one formula of both the
/// batch and the tests' references. `b` is overwritten.
Matrix expansion_variance_of_columns(const VarianceFactors& f, Matrix& b, const Vector& k);

/// A lower-triangular m × m factor stored for the real-time predictor: row
/// by row, each row's off-diagonal part padded with zeros to whole SIMD
/// groups (about m²/2 doubles), the reciprocal diagonal apart.
class TriangularRows {
 public:
  TriangularRows() = default;
  /// Copies the lower triangle of `l` (m × m). Allocates.
  explicit TriangularRows(const Matrix& l);
  /// y = L⁻¹·b (forward substitution, one SIMD dot product per row) and
  /// returns ‖y‖². `b` has m values, `y` room for `padded()` (its padding is
  /// zeroed). No allocation. O(m²/2).
  double solve(const double* b, double* y) const noexcept;
  /// out = Lᵀ·h (m values each). No allocation. O(m²/2).
  void transpose_times(const double* h, double* out) const noexcept;
  Index size() const noexcept { return m_; }
  /// m rounded up to whole SIMD groups (the length `y` needs).
  Index padded() const noexcept { return round_up(m_, kPredictorPad); }
  std::size_t memory_bytes() const noexcept {
    return (values_.size() + diagonal_.size() + inverse_diagonal_.size()) * sizeof(double);
  }

 private:
  Index m_ = 0;
  std::vector<double> values_;
  std::vector<Index> offset_;
  std::vector<double> diagonal_;
  std::vector<double> inverse_diagonal_;
};

/// The variance factors of a part copied for the real-time predictor, and
/// the per-sample finish: the factor index of each joint and its s² and λ.
struct PredictorVariance {
  bool available = false;
  std::vector<TriangularRows> factors;  ///< per λ
  TriangularRows prior;                 ///< DTC / sparse: L
  std::vector<double> lambdas;
  std::vector<Index> index;  ///< per joint of the part: its factor
  std::vector<double> signal;
  std::vector<int> joints;
  Vector work, work2;  ///< scratch of padded length
  Vector u;            ///< per λ: v/s² of the current sample

  PredictorVariance() = default;
  /// Copies `v` for a part whose joints are `joints` with `lambda` (nothing
  /// when it has no variance: `available` false). Allocates.
  PredictorVariance(const PartVariance& v, const std::vector<int>& joints, const std::vector<double>& lambda,
                    Index padded);
  /// latent[joint] = s²·values[l], prior[joint] = s²·p for each joint.
  void scatter(const double* values, double p, double* latent, double* prior) const noexcept;
  std::size_t memory_bytes() const noexcept;
};

}  // namespace dynkern::detail
