// The rigid-body regressor Y(q, q̇, q̈) of a general chain (docs/robot.md,
// "Regressor"). The wrench of link j about its origin, in its frame, is
// linear in π_j:
//
//     f_j = m v̇ + ([ω̇]× + [ω]×²)·h,   n_j = I ω̇ + ω × (I ω) + h × v̇,
//
// and joint i's torque is the power of that wrench along joint i's axis,
// carried out to link j's frame as a unit twist (u, ℓ) — angular part u,
// linear part ℓ at link j's origin: τ_i = Σ_{j ≥ i} uᵀ n_j + ℓᵀ f_j. So
// Y(i, block j) = [ℓ·v̇ | ℓ × ω̇ + ω × (ω × ℓ) + v̇ × u | the coefficients of
// uᵀ I ω̇ + (u × ω)ᵀ I ω in the six entries of I]. The twists move outwards
// one link at a time, (u, ℓ) ← (Eᵀu, Eᵀ(ℓ + u × p)): O(N²) per sample, about
// 70 multiplications per (i, j) pair, after one forward kinematic pass.
#include "dynkern/robot/regressor.hpp"

#include <cmath>
#include <string>

#include "dynkern/core/error.hpp"
#include "robot/chain.hpp"
#include "robot/chain_kernels.hpp"

namespace dynkern {

using detail::cross;
using detail::dot;
using detail::load;
using detail::store;
using detail::V3;

void RegressorOptions::validate() const {
  if (!std::isfinite(coulomb_smoothing) || coulomb_smoothing < 0.0) {
    throw_invalid("coulomb_smoothing", "a finite value >= 0", format_value(coulomb_smoothing));
  }
}

void regressor_of_row(const RobotModel& model, RneaWorkspace& ws, const MatrixCRef& x, Index s, double* state,
                      double* y, Index ldy, const RegressorOptions& options) {
  const Index n = 3 * static_cast<Index>(model.dof());
  for (Index c = 0; c < n; ++c) state[c] = x(s, c);
  regressor(model, ws, state, state + n / 3, state + 2 * n / 3, y, ldy, options);
}

void regressor(const RobotModel& model, RneaWorkspace& ws, const double* q, const double* qd, const double* qdd,
               double* y, Index ldy, const RegressorOptions& options) {
  const int n = model.dof();
  if (ws.dof() != n) {
    throw_invalid("workspace", "a workspace for " + std::to_string(n) + " joints", "one for " + std::to_string(ws.dof()));
  }
  if (ldy < n) throw_invalid("ldy", "a leading dimension >= " + std::to_string(n), std::to_string(ldy));
  options.validate();
  const detail::Layout l = detail::layout(ws.data(), n);
  detail::chain_transforms(model, q, l);
  detail::chain_forward<true, true>(model, l, qd, qdd);

  const Index cols = parameter_count(n);
  for (Index c = 0; c < cols; ++c) {
    double* col = y + c * ldy;
    for (int r = 0; r < n; ++r) col[r] = 0.0;
  }
  for (int j = 0; j < n; ++j) {
    const RneaJointConstants& kj = model.joint_constants(j);
    const double* b = l.chain + detail::kChainStride * j;
    const double* e = b + detail::kE;
    const V3 p = load(b + detail::kP);
    // Carry the axes of joints 0 … j−1 into link j's frame; add joint j's own.
    for (int i = 0; i < j; ++i) {
      double* t = l.twist + 6 * i;
      const V3 u = load(t), ell = load(t + 3);
      store(t, detail::mul_t(e, u));
      store(t + 3, detail::mul_t(e, ell + cross(u, p)));
    }
    const V3 axis{kj.axis[0], kj.axis[1], kj.axis[2]};
    const V3 zero{0.0, 0.0, 0.0};
    store(l.twist + 6 * j, kj.prismatic ? zero : axis);
    store(l.twist + 6 * j + 3, kj.prismatic ? axis : zero);

    const V3 w = load(b + detail::kW), wd = load(b + detail::kWd), vd = load(b + detail::kVd);
    double* block = y + static_cast<Index>(kLinkParameters) * j * ldy;
    for (int i = 0; i <= j; ++i) {
      const V3 u = load(l.twist + 6 * i), ell = load(l.twist + 6 * i + 3);
      const V3 yh = cross(ell, wd) + cross(w, cross(w, ell)) + cross(vd, u);
      const V3 x = cross(u, w);  // (u × ω)ᵀ I ω: x against ω
      double* row = block + i;
      row[0] = dot(ell, vd);
      row[ldy] = yh.x;
      row[2 * ldy] = yh.y;
      row[3 * ldy] = yh.z;
      row[4 * ldy] = u.x * wd.x + x.x * w.x;
      row[5 * ldy] = (u.x * wd.y + u.y * wd.x) + (x.x * w.y + x.y * w.x);
      row[6 * ldy] = (u.x * wd.z + u.z * wd.x) + (x.x * w.z + x.z * w.x);
      row[7 * ldy] = u.y * wd.y + x.y * w.y;
      row[8 * ldy] = (u.y * wd.z + u.z * wd.y) + (x.y * w.z + x.z * w.y);
      row[9 * ldy] = u.z * wd.z + x.z * w.z;
    }
  }
  const double eps = options.coulomb_smoothing;
  for (int i = 0; i < n; ++i) {
    double* f = y + (static_cast<Index>(kLinkParameters) * n + kJointFrictionParameters * i) * ldy + i;
    const double v = qd[i];
    f[0] = v;
    f[ldy] = detail::coulomb_shape(v, eps);
    f[2 * ldy] = 1.0;
  }
}

void regressor(const RobotModel& model, RneaWorkspace& ws, const VectorCRef& q, const VectorCRef& qd,
               const VectorCRef& qdd, MatrixRef y, const RegressorOptions& options) {
  const int n = model.dof();
  for (const auto& [v, name] : {std::pair{&q, "q"}, std::pair{&qd, "qd"}, std::pair{&qdd, "qdd"}}) {
    if (v->size() != n) throw_invalid(name, std::to_string(n) + " entries", std::to_string(v->size()));
  }
  if (y.rows() != n || y.cols() != parameter_count(n)) {
    throw_invalid("y", std::to_string(n) + " x " + std::to_string(parameter_count(n)),
                  std::to_string(y.rows()) + " x " + std::to_string(y.cols()));
  }
  regressor(model, ws, q.data(), qd.data(), qdd.data(), y.data(), y.outerStride(), options);
}

}  // namespace dynkern
