#pragma once
// Building blocks of the dynamics of the general chain, shared by the RNEA
// (rnea_chain.cpp) and the regressor (regressor.cpp): 3-vectors in
// registers, the workspace layout, the joint transforms and the forward
// kinematic recursion. Include only from src/robot/ (-ffp-contract=off).
#include "dynkern/robot/rnea.hpp"
#include "robot/trig.hpp"

namespace dynkern::detail {

struct V3 {
  double x, y, z;
};

inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 load(const double* p) { return {p[0], p[1], p[2]}; }
inline void store(double* p, V3 v) {
  p[0] = v.x;
  p[1] = v.y;
  p[2] = v.z;
}
// R·v and Rᵀ·v for a row-major 3 × 3 matrix.
inline V3 mul(const double* r, V3 v) {
  return {r[0] * v.x + r[1] * v.y + r[2] * v.z, r[3] * v.x + r[4] * v.y + r[5] * v.z,
          r[6] * v.x + r[7] * v.y + r[8] * v.z};
}
inline V3 mul_t(const double* r, V3 v) {
  return {r[0] * v.x + r[3] * v.y + r[6] * v.z, r[1] * v.x + r[4] * v.y + r[7] * v.z,
          r[2] * v.x + r[5] * v.y + r[8] * v.z};
}

// I·v for link standard parameters (inertia about the frame origin).
inline V3 inertia_times(const RneaJointConstants& k, V3 v) {
  return {k.ixx * v.x + k.ixy * v.y + k.ixz * v.z, k.ixy * v.x + k.iyy * v.y + k.iyz * v.z,
          k.ixz * v.x + k.iyz * v.y + k.izz * v.z};
}

inline int padded(int dof) { return (dof + kTrigBlock - 1) / kTrigBlock * kTrigBlock; }

// Workspace layout (RneaWorkspace's buffer). DH fast path: per link F, N (6);
// θ, sin θ, cos θ for all joints, each padded to the trig block; two
// N-vectors for mass_matrix. General chain, after it: per joint the link
// rotation E_i (9, row-major, link i → link i−1), the origin p_i of link i in
// link i−1 (3), the link's ω, ω̇, v̇ in its frame (9); then 6 values per
// joint for the regressor (joint axes as twists).
constexpr int kDhStride = 6;
constexpr int kChainStride = 21;

inline std::size_t workspace_size(int dof) {
  return static_cast<std::size_t>((kDhStride + kChainStride + 6) * dof + 3 * padded(dof) + 2 * dof);
}

struct Layout {
  double* links;   // DH: F, N per link
  double* theta;   // joint angles (padded)
  double* sin;
  double* cos;
  double* unit;    // N scratch values (zero accelerations, unit vectors)
  double* column;  // N scratch values
  double* chain;   // general: kChainStride per joint
  double* twist;   // regressor: 6 per joint
};

inline Layout layout(double* buf, int dof) {
  const int p = padded(dof);
  Layout l{};
  l.links = buf;
  l.theta = buf + kDhStride * dof;
  l.sin = l.theta + p;
  l.cos = l.sin + p;
  l.unit = l.cos + p;
  l.column = l.unit + dof;
  l.chain = l.column + dof;
  l.twist = l.chain + kChainStride * dof;
  return l;
}

// Offsets inside a joint's kChainStride block.
constexpr int kE = 0, kP = 9, kW = 12, kWd = 15, kVd = 18;

// E_i = R_o·Rot(a, q_i) (rotational) or R_o (prismatic), and p_i = t_o
// (rotational) or t_o + R_o·a·q_i (prismatic), for every joint.
inline void chain_transforms(const RobotModel& model, const double* q, const Layout& l) {
  const int n = model.dof();
  for (int i = 0; i < n; ++i) l.theta[i] = q[i];
  sincos_array(l.theta, padded(n), l.sin, l.cos);
  for (int i = 0; i < n; ++i) {
    const RneaJointConstants& k = model.joint_constants(i);
    double* b = l.chain + kChainStride * i;
    const double* r = k.rotation;
    const V3 a{k.axis[0], k.axis[1], k.axis[2]};
    if (k.prismatic) {
      for (int e = 0; e < 9; ++e) b[kE + e] = r[e];
      const V3 shift = q[i] * mul(r, a);
      store(b + kP, V3{k.translation[0], k.translation[1], k.translation[2]} + shift);
      continue;
    }
    // Rodrigues: Rot = c·1 + s·[a]× + (1 − c)·a·aᵀ.
    const double s = l.sin[i], c = l.cos[i], t = 1.0 - c;
    const double rot[9] = {c + t * a.x * a.x,       t * a.x * a.y - s * a.z, t * a.x * a.z + s * a.y,
                           t * a.x * a.y + s * a.z, c + t * a.y * a.y,       t * a.y * a.z - s * a.x,
                           t * a.x * a.z - s * a.y, t * a.y * a.z + s * a.x, c + t * a.z * a.z};
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) {
        b[kE + 3 * row + col] = r[3 * row] * rot[col] + r[3 * row + 1] * rot[3 + col] + r[3 * row + 2] * rot[6 + col];
      }
    }
    for (int e = 0; e < 3; ++e) b[kP + e] = k.translation[e];
  }
}

// Forward recursion from the base (ω₀ = ω̇₀ = 0, v̇₀ = −g when Gravity): ω_i,
// ω̇_i and the acceleration v̇_i of link i's origin, in link i's frame.
// Velocity = false drops every ω term (q̇ = 0).
template <bool Velocity, bool Gravity>
void chain_forward(const RobotModel& model, const Layout& l, const double* qd, const double* qdd) {
  const int n = model.dof();
  V3 w{0.0, 0.0, 0.0}, wd{0.0, 0.0, 0.0}, vd{0.0, 0.0, 0.0};
  if constexpr (Gravity) {
    const Eigen::Vector3d& g = model.gravity();
    vd = {-g.x(), -g.y(), -g.z()};
  }
  for (int i = 0; i < n; ++i) {
    const RneaJointConstants& k = model.joint_constants(i);
    double* b = l.chain + kChainStride * i;
    const double* e = b + kE;
    const V3 p = load(b + kP);
    const V3 a{k.axis[0], k.axis[1], k.axis[2]};
    // Acceleration of origin i (frame i−1), then everything into frame i.
    V3 vo = vd + cross(wd, p);
    if constexpr (Velocity) vo = vo + cross(w, cross(w, p));
    const V3 w_in = mul_t(e, w);
    wd = mul_t(e, wd);
    vd = mul_t(e, vo);
    if (k.prismatic) {
      vd = vd + qdd[i] * a;
      if constexpr (Velocity) vd = vd + cross(2.0 * w_in, qd[i] * a);
      w = w_in;
    } else {
      wd = wd + qdd[i] * a;
      if constexpr (Velocity) {
        const V3 spin = qd[i] * a;
        wd = wd + cross(w_in, spin);
        w = w_in + spin;
      }
    }
    if constexpr (Velocity) store(b + kW, w);
    store(b + kWd, wd);
    store(b + kVd, vd);
  }
}

// The Newton–Euler recursion of the general chain, with `chain_transforms`
// already in the workspace: forward kinematics, the link wrenches about their
// origins, F_i = m v̇ + ω̇ × h + ω × (ω × h) and N_i = I ω̇ + ω × (I ω) + h × v̇,
// then backward f_i = F_i + E_{i+1} f_{i+1}, n_i = N_i + E_{i+1} n_{i+1} +
// p_{i+1} × (E_{i+1} f_{i+1}), and τ_i = a_i · n_i (rotational) or a_i · f_i.
template <bool Velocity, bool Gravity>
void chain_newton_euler(const RobotModel& model, const Layout& l, const double* qd, const double* qdd, double* tau) {
  const int n = model.dof();
  chain_forward<Velocity, Gravity>(model, l, qd, qdd);
  V3 f{0.0, 0.0, 0.0}, m{0.0, 0.0, 0.0};
  for (int i = n - 1; i >= 0; --i) {
    const RneaJointConstants& k = model.joint_constants(i);
    const double* b = l.chain + kChainStride * i;
    const V3 wd = load(b + kWd), vd = load(b + kVd);
    const V3 h{k.hx, k.hy, k.hz};
    V3 force = k.mass * vd + cross(wd, h);
    V3 moment = inertia_times(k, wd) + cross(h, vd);
    if constexpr (Velocity) {
      const V3 w = load(b + kW);
      force = force + cross(w, cross(w, h));
      moment = moment + cross(w, inertia_times(k, w));
    }
    if (i + 1 < n) {
      const double* c = l.chain + kChainStride * (i + 1);
      const V3 fc = mul(c + kE, f);
      force = force + fc;
      moment = moment + mul(c + kE, m) + cross(load(c + kP), fc);
    }
    f = force;
    m = moment;
    const V3 a{k.axis[0], k.axis[1], k.axis[2]};
    tau[i] = k.prismatic ? dot(a, f) : dot(a, m);
  }
}

}  // namespace dynkern::detail
