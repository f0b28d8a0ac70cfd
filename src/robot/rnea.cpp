// Recursive Newton–Euler inverse dynamics (Luh, Walker & Paul 1980; Craig
// §6.5). Two paths: general chains run chain_newton_euler
// (robot/chain_kernels.hpp); DH chains keep the fast path below, in the link
// frames of the standard DH convention, written for speed:
// every quantity is a 3-vector in registers, each link's rotation is applied
// as Rot_z then Rot_x (8 multiplications instead of a 3×3 product), the
// constant parts of the transforms (cos α, sin α, p*) are precomputed in the
// model, and the link wrench is taken about the frame origin with the
// inertia already moved there (parallel-axis theorem), so no per-call
// 3×3 algebra remains. Compiled with -ffp-contract=off (docs/design.md).
#include "dynkern/robot/rnea.hpp"

#include <cmath>
#include <string>

#include "dynkern/core/error.hpp"
#include "robot/chain_kernels.hpp"

namespace dynkern {

namespace {

using detail::cross;
using detail::Layout;
using detail::load;
using detail::padded;
using detail::store;
using detail::V3;
constexpr int kStride = detail::kDhStride;

// Rᵀ·v with R = Rot_z(θ)·Rot_x(α): frame i−1 coordinates → frame i.
inline V3 rotate_into(double c, double s, double ca, double sa, V3 v) {
  const double ux = c * v.x + s * v.y;
  const double uy = c * v.y - s * v.x;
  return {ux, ca * uy + sa * v.z, ca * v.z - sa * uy};
}

// R·v: frame i coordinates → frame i−1.
inline V3 rotate_out_of(double c, double s, double ca, double sa, V3 v) {
  const double uy = ca * v.y - sa * v.z;
  const double uz = sa * v.y + ca * v.z;
  return {c * v.x - s * uy, s * v.x + c * uy, uz};
}

// I·v for the symmetric inertia about the frame origin.
inline V3 inertia_times(const RneaLinkConstants& k, V3 v) {
  return {k.ixx * v.x + k.ixy * v.y + k.ixz * v.z, k.ixy * v.x + k.iyy * v.y + k.iyz * v.z,
          k.ixz * v.x + k.iyz * v.y + k.izz * v.z};
}

// sin and cos of every joint angle q_i + θ_i at once (vectorised blocks).
void joint_trig(const RobotModel& model, const double* q, const Layout& l) {
  const int n = model.dof();
  for (int i = 0; i < n; ++i) l.theta[i] = q[i] + model.constants(i).theta_offset;
  detail::sincos_array(l.theta, padded(n), l.sin, l.cos);
}

// The recursion proper, with the joint trigonometry already in `buf`.
// Velocity = false drops every ω term (q̇ = 0); Gravity = false starts from a
// base at rest instead of one accelerating upwards by −g.
template <bool Velocity, bool Gravity>
void newton_euler(const RobotModel& model, const Layout& lay, const double* qd, const double* qdd, double* tau) {
  const int n = model.dof();
  V3 w{0.0, 0.0, 0.0};   // angular velocity of the previous link, its frame
  V3 wd{0.0, 0.0, 0.0};  // angular acceleration
  V3 vd{0.0, 0.0, 0.0};  // linear acceleration of the previous frame's origin
  if constexpr (Gravity) {
    const Eigen::Vector3d& g = model.gravity();
    vd = {-g.x(), -g.y(), -g.z()};
  }
  for (int i = 0; i < n; ++i) {
    const RneaLinkConstants& k = model.constants(i);
    double* b = lay.links + kStride * i;
    const double c = lay.cos[i];
    const double s = lay.sin[i];
    // Add joint i's rotation about z of frame i−1, then change to frame i.
    V3 w1 = w;
    V3 wd1{wd.x, wd.y, wd.z + qdd[i]};
    if constexpr (Velocity) {
      const double v = qd[i];
      w1.z += v;
      wd1.x += v * w.y;  // ω × (q̇ z) = q̇ (ω_y, −ω_x, 0)
      wd1.y -= v * w.x;
    }
    wd = rotate_into(c, s, k.cos_alpha, k.sin_alpha, wd1);
    vd = rotate_into(c, s, k.cos_alpha, k.sin_alpha, vd);
    const V3 p{k.px, k.py, k.pz};
    const V3 h{k.hx, k.hy, k.hz};
    V3 force;
    V3 moment;
    if constexpr (Velocity) {
      w = rotate_into(c, s, k.cos_alpha, k.sin_alpha, w1);
      vd = vd + cross(wd, p) + cross(w, cross(w, p));
      force = k.mass * vd + cross(wd, h) + cross(w, cross(w, h));
      moment = inertia_times(k, wd) + cross(w, inertia_times(k, w)) + cross(h, vd);
    } else {
      vd = vd + cross(wd, p);
      force = k.mass * vd + cross(wd, h);
      moment = inertia_times(k, wd) + cross(h, vd);
    }
    store(b, force);
    store(b + 3, moment);
  }
  // Backward: f = force on link i from link i−1 (frame i), m = moment about
  // origin i−1 (on joint i's axis).
  V3 f{0.0, 0.0, 0.0};
  V3 m{0.0, 0.0, 0.0};
  for (int i = n - 1; i >= 0; --i) {
    const RneaLinkConstants& k = model.constants(i);
    const double* b = lay.links + kStride * i;
    V3 fi = load(b);
    V3 ni = load(b + 3);
    if (i + 1 < n) {
      const RneaLinkConstants& kc = model.constants(i + 1);
      const double cc = lay.cos[i + 1];
      const double sc = lay.sin[i + 1];
      fi = fi + rotate_out_of(cc, sc, kc.cos_alpha, kc.sin_alpha, f);
      ni = ni + rotate_out_of(cc, sc, kc.cos_alpha, kc.sin_alpha, m);
    }
    f = fi;
    m = ni + cross(V3{k.px, k.py, k.pz}, fi);
    // Joint i's axis z_{i−1} in frame i is (0, sin α, cos α).
    tau[i] = k.sin_alpha * m.y + k.cos_alpha * m.z;
  }
}

void check_workspace(const RobotModel& model, const RneaWorkspace& ws) {
  if (ws.dof() != model.dof()) {
    throw_invalid("workspace", "a workspace for " + std::to_string(model.dof()) + " joints",
                  "one for " + std::to_string(ws.dof()));
  }
}

void check_size(const char* name, Index size, int dof) {
  if (size != dof) throw_invalid(name, std::to_string(dof) + " entries", std::to_string(size));
}

// One recursion on either path; the joint transforms must be in `l`.
template <bool Velocity, bool Gravity>
void dynamics(const RobotModel& model, const Layout& l, const double* qd, const double* qdd, double* tau) {
  if (model.is_dh()) {
    newton_euler<Velocity, Gravity>(model, l, qd, qdd, tau);
  } else {
    detail::chain_newton_euler<Velocity, Gravity>(model, l, qd, qdd, tau);
  }
}

// The joint transforms of either path.
Layout prepare(const RobotModel& model, RneaWorkspace& ws, const double* q) {
  check_workspace(model, ws);
  const Layout l = detail::layout(ws.data(), model.dof());
  if (model.is_dh()) {
    joint_trig(model, q, l);
  } else {
    detail::chain_transforms(model, q, l);
  }
  return l;
}

}  // namespace

RneaWorkspace::RneaWorkspace(int dof) : dof_(dof < 0 ? 0 : dof) { buffer_.assign(detail::workspace_size(dof_), 0.0); }

void rnea(const RobotModel& model, RneaWorkspace& ws, const double* q, const double* qd, const double* qdd,
          double* tau) {
  const Layout l = prepare(model, ws, q);
  dynamics<true, true>(model, l, qd, qdd, tau);
}

void rnea(const RobotModel& model, RneaWorkspace& ws, const VectorCRef& q, const VectorCRef& qd,
          const VectorCRef& qdd, Eigen::Ref<Vector> tau) {
  const int n = model.dof();
  check_size("q", q.size(), n);
  check_size("qd", qd.size(), n);
  check_size("qdd", qdd.size(), n);
  check_size("tau", tau.size(), n);
  rnea(model, ws, q.data(), qd.data(), qdd.data(), tau.data());
}

void gravity_torques(const RobotModel& model, RneaWorkspace& ws, const VectorCRef& q, Eigen::Ref<Vector> tau) {
  const int n = model.dof();
  check_size("q", q.size(), n);
  check_size("tau", tau.size(), n);
  const Layout l = prepare(model, ws, q.data());
  for (int i = 0; i < n; ++i) l.unit[i] = 0.0;
  dynamics<false, true>(model, l, nullptr, l.unit, tau.data());
}

void bias_torques(const RobotModel& model, RneaWorkspace& ws, const VectorCRef& q, const VectorCRef& qd,
                  Eigen::Ref<Vector> tau) {
  const int n = model.dof();
  check_size("q", q.size(), n);
  check_size("qd", qd.size(), n);
  check_size("tau", tau.size(), n);
  const Layout l = prepare(model, ws, q.data());
  for (int i = 0; i < n; ++i) l.unit[i] = 0.0;
  dynamics<true, false>(model, l, qd.data(), l.unit, tau.data());
}

void mass_matrix(const RobotModel& model, RneaWorkspace& ws, const VectorCRef& q, MatrixRef m) {
  const int n = model.dof();
  check_size("q", q.size(), n);
  if (m.rows() != n || m.cols() != n) {
    throw_invalid("mass matrix", std::to_string(n) + " x " + std::to_string(n),
                  std::to_string(m.rows()) + " x " + std::to_string(m.cols()));
  }
  const Layout l = prepare(model, ws, q.data());
  for (int i = 0; i < n; ++i) l.unit[i] = 0.0;
  for (int j = 0; j < n; ++j) {
    l.unit[j] = 1.0;
    dynamics<false, false>(model, l, nullptr, l.unit, l.column);
    l.unit[j] = 0.0;
    for (int i = 0; i < n; ++i) m(i, j) = l.column[i];
  }
}

}  // namespace dynkern
