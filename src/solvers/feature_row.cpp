#include "solvers/feature_row.hpp"

#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <cmath>

namespace dynkern::detail {

namespace {

using Vec = xsimd::batch<double>;
constexpr Index kLanes = static_cast<Index>(Vec::size);

Index padded(Index n) { return (n + kLanes - 1) / kLanes * kLanes; }

// c[i] = cos(arg[i])·scale, s[i] = sin(arg[i])·scale for i < len, computed in
// whole vectors (the buffers are padded to a multiple of the lane count).
void sincos_scaled(const double* arg, Index len, double scale, double* c, double* s) {
  for (Index i = 0; i < len; i += kLanes) {
    const auto [sv, cv] = xsimd::sincos(Vec::load_unaligned(arg + i));
    (cv * scale).store_unaligned(c + i);
    (sv * scale).store_unaligned(s + i);
  }
}

// out[r] = Σ_f v[f]·t(r, f) for r < rows, t column-major rows × cols.
void project(const Matrix& t, const double* v, double* out) {
  const Index rows = t.rows();
  std::fill(out, out + rows, 0.0);
  for (Index f = 0; f < t.cols(); ++f) {
    const double vf = v[f];
    const double* col = t.col(f).data();
    for (Index r = 0; r < rows; ++r) out[r] += vf * col[r];
  }
}

Index ipow(Index b, int e) {
  Index r = 1;
  for (int i = 0; i < e; ++i) r *= b;
  return r;
}

}  // namespace

FeatureRow::FeatureRow(const FeatureMap& map) {
  const KernelParams& p = map.kernel;
  dof_ = p.dof;
  general_inputs_ = p.inputs;
  dimension_ = map.dimension();
  active_ = JointSelection(p.dof, p.ignore_q).active();
  const int na = static_cast<int>(active_.size());
  const int N = p.dof;
  const Index pav = N + static_cast<Index>(N) * (N + 1) / 2;
  Index scratch = 1;

  gaussian_pairs_ = map.gaussian_frequencies.cols();
  if (gaussian_pairs_ > 0) {
    gaussian_trig_ = p.type != KernelType::Rbf;
    gaussian_scale_ = map.gaussian_scale;
    gaussian_t_ = map.gaussian_frequencies.transpose();
    phi_.resize(map.gaussian_frequencies.rows());
    scratch = std::max(scratch, gaussian_pairs_);
  }
  pol_exact_ = map.pol_exact;
  if (pol_exact_) {
    pol_exact_scale_ = map.pol_exact_scale;
    pol_c_ = std::pow(p.sigma / (1.0 + p.sigma), na);
    pol_inv_ = 1.0 / std::sqrt(1.0 + p.sigma);
    pol_rs_ = std::sqrt(p.sigma);
    const Index d3 = ipow(3, na);
    const Index d6 = ipow(6, na);
    t3_.resize(d3);
    n3_.resize(d3);
    t6_.resize(d6);
    n6_.resize(d6);
    psi_.resize(d6 + d3 + 1);
  }
  product_pairs_ = map.pol_product_frequencies.cols();
  if (product_pairs_ > 0) {
    product_scale_ = map.pol_product_scale;
    product_freq_t_ = map.pol_product_frequencies.transpose();
    product_sign_t_ = map.pol_product_signs.transpose();
    scratch = std::max(scratch, product_pairs_);
  }
  angle_pairs_ = map.pol_angle_frequencies.cols();
  if (angle_pairs_ > 0) {
    angle_scale_ = map.pol_angle_scale;
    angle_freq_t_ = map.pol_angle_frequencies.transpose();
    scratch = std::max(scratch, angle_pairs_);
  }
  if (pol_exact_ || product_pairs_ > 0) av_.resize(pav);
  angles_.resize(std::max(na, 1));
  const Index s = padded(scratch);
  arg_ = Vector::Zero(s);
  proj_ = Vector::Zero(s);
  cos_ = Vector::Zero(s);
  sin_ = Vector::Zero(s);
}

std::size_t FeatureRow::memory_bytes() const {
  const Index doubles = gaussian_t_.size() + phi_.size() + t3_.size() + t6_.size() + n3_.size() + n6_.size() +
                        psi_.size() + angles_.size() + product_freq_t_.size() + product_sign_t_.size() + angle_freq_t_.size() +
                        av_.size() + arg_.size() + proj_.size() + cos_.size() + sin_.size();
  return static_cast<std::size_t>(doubles) * sizeof(double) + active_.size() * sizeof(int);
}

void FeatureRow::evaluate(const double* x, double* z) noexcept {
  const int N = dof_;
  const double* q = x;
  const double* qd = x + N;
  const double* qdd = x + 2 * N;
  if (pol_exact_ || product_pairs_ > 0) fill_av(qd, qdd);
  Index col = 0;
  if (gaussian_pairs_ > 0) col += gaussian_block(q, qd, z + col);
  if (pol_exact_) col += pol_exact_block(q, z + col);
  if (product_pairs_ > 0 || angle_pairs_ > 0) random_pol_blocks(q, z + col);
}

void FeatureRow::fill_av(const double* qd, const double* qdd) noexcept {
  // a = (q̈/√N, q̇⊗q̇/N), symmetric packing (as av_features).
  const int N = dof_;
  const double rn = 1.0 / std::sqrt(static_cast<double>(N));
  for (int k = 0; k < N; ++k) av_[k] = qdd[k] * rn;
  Index c = N;
  for (int k = 0; k < N; ++k) {
    for (int l = k; l < N; ++l) {
      const double w = (k == l ? 1.0 : std::sqrt(2.0)) / N;
      av_[c++] = qd[k] * qd[l] * w;
    }
  }
}

Index FeatureRow::gaussian_block(const double* q, const double* qd, double* z) noexcept {
  const int N = dof_;
  const int na = static_cast<int>(active_.size());
  Index f = 0;
  if (general_inputs_ > 0) {
    for (int k = 0; k < general_inputs_; ++k) phi_[k] = q[k];  // rbf on general inputs: φ = x
  } else if (gaussian_trig_) {
    for (int a = 0; a < na; ++a) phi_[f + a] = std::cos(q[active_[static_cast<std::size_t>(a)]]);
    for (int a = 0; a < na; ++a) phi_[f + na + a] = std::sin(q[active_[static_cast<std::size_t>(a)]]);
    f += 2 * na;
  } else {
    for (int a = 0; a < na; ++a) phi_[f + a] = q[active_[static_cast<std::size_t>(a)]];
    f += na;
  }
  if (general_inputs_ == 0) {
    for (int k = 0; k < 2 * N; ++k) phi_[f + k] = qd[k];  // q̇ and q̈, contiguous in x
  }
  const Index P = gaussian_pairs_;
  project(gaussian_t_, phi_.data(), arg_.data());
  sincos_scaled(arg_.data(), P, gaussian_scale_, cos_.data(), sin_.data());
  std::copy(cos_.data(), cos_.data() + P, z);
  std::copy(sin_.data(), sin_.data() + P, z + P);
  return 2 * P;
}

Index FeatureRow::pol_exact_block(const double* q, double* z) noexcept {
  // Φ ⊗-products of u_i = (cos q_i, sin q_i, √σ)/√(1+σ) and of their
  // symmetric squares (as pol_exact_rows), index a·3 + b (a·6 + b).
  const double r2 = std::sqrt(2.0);
  Index d3 = 1;
  Index d6 = 1;
  t3_[0] = 1.0;
  t6_[0] = 1.0;
  for (int j : active_) {
    const double u[3] = {std::cos(q[j]) * pol_inv_, std::sin(q[j]) * pol_inv_, pol_rs_ * pol_inv_};
    const double s6[6] = {u[0] * u[0],        u[1] * u[1],        u[2] * u[2],
                          r2 * (u[0] * u[1]), r2 * (u[0] * u[2]), r2 * (u[1] * u[2])};
    for (Index a = 0; a < d3; ++a) {
      for (int b = 0; b < 3; ++b) n3_[a * 3 + b] = t3_[a] * u[b];
    }
    for (Index a = 0; a < d6; ++a) {
      for (int b = 0; b < 6; ++b) n6_[a * 6 + b] = t6_[a] * s6[b];
    }
    d3 *= 3;
    d6 *= 6;
    t3_.head(d3).swap(n3_.head(d3));
    t6_.head(d6).swap(n6_.head(d6));
  }
  const Index dpsi = d6 + d3 + 1;
  const double mid = std::sqrt(2.0 * (1.0 - pol_c_));
  for (Index b = 0; b < d6; ++b) psi_[b] = t6_[b];
  for (Index b = 0; b < d3; ++b) psi_[d6 + b] = mid * t3_[b];
  psi_[dpsi - 1] = 1.0 - pol_c_;
  const double scale = pol_exact_scale_;
  for (Index i = 0; i < av_.size(); ++i) {
    double* zi = z + i * dpsi;
    for (Index b = 0; b < dpsi; ++b) zi[b] = scale * (av_[i] * psi_[b]);
  }
  const Index col = av_.size() * dpsi;
  // Φ₀: ⊗u without its all-√σ component (the last one).
  for (Index b = 0; b + 1 < d3; ++b) z[col + b] = scale * t3_[b];
  return col + d3 - 1;
}

void FeatureRow::random_pol_blocks(const double* q, double* z) noexcept {
  const int na = static_cast<int>(active_.size());
  double* qv = angles_.data();  // the used angles, gathered once
  for (int a = 0; a < na; ++a) qv[a] = q[active_[static_cast<std::size_t>(a)]];
  Index col = 0;
  if (product_pairs_ > 0) {
    const Index R = product_pairs_;
    project(product_freq_t_, qv, arg_.data());
    project(product_sign_t_, av_.data(), proj_.data());
    sincos_scaled(arg_.data(), R, product_scale_, cos_.data(), sin_.data());
    for (Index r = 0; r < R; ++r) {
      z[col + r] = cos_[r] * proj_[r];
      z[col + R + r] = sin_[r] * proj_[r];
    }
    col += 2 * R;
  }
  if (angle_pairs_ > 0) {
    const Index R = angle_pairs_;
    project(angle_freq_t_, qv, arg_.data());
    sincos_scaled(arg_.data(), R, angle_scale_, cos_.data(), sin_.data());
    std::copy(cos_.data(), cos_.data() + R, z + col);
    std::copy(sin_.data(), sin_.data() + R, z + col + R);
  }
}

}  // namespace dynkern::detail
