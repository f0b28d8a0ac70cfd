#pragma once
// Independent references for the robot simulator's tests and benchmarks:
// an Euler–Lagrange computation from forward kinematics (written from the
// textbook, sharing nothing with src/robot/ but the model's description), and
// a KDL chain built from a DH RobotModel.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <type_traits>
#include <vector>

#include "dynkern/robot/robot.hpp"

#ifdef DYNKERN_TEST_WITH_KDL
#include <kdl/chain.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/frames.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#endif

// GCC 12 reports -Warray-bounds false positives for AVX-512 loads inlined
// from Eigen's fixed 3-vector expressions in this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif

namespace dynkern::test {

// Homogeneous transform of standard DH: Rot_z(θ)·Trans_z(d)·Trans_x(a)·Rot_x(α).
inline Eigen::Matrix4d dh_transform(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Matrix4d t;
  t << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,   //
      0, sa, ca, d,                    //
      0, 0, 0, 1;
  return t;
}

// Euler–Lagrange dynamics of a serial chain (DH links, or general joints —
// revolute, continuous, prismatic — from 4 × 4 transforms):
//   M(q)  = Σ_i m_i J_vᵀJ_v + J_ωᵀ R_i I_i R_iᵀ J_ω   (kinetic energy ½ q̇ᵀMq̇)
//   C(q, q̇)q̇ from the Christoffel symbols of M, ∂M/∂q by finite differences
//   g(q)  = ∂V/∂q by finite differences of V = −Σ_i m_i gᵀ p_ci
class EulerLagrange {
 public:
  explicit EulerLagrange(const RobotModel& model) : model_(model), n_(model.dof()) {}

  // Per joint j (0-based) its axis and a point on it in the base frame and
  // whether it slides; per link i (1-based) its rotation and COM.
  struct Kinematics {
    std::vector<Eigen::Vector3d> axis, origin;
    std::vector<bool> prismatic;
    std::vector<Eigen::Matrix3d> rot;   // R_i, i = 0..N (R_0 = I)
    std::vector<Eigen::Vector3d> com;   // p_ci, i = 1..N stored at index i
  };

  double mass(int i) const { return model_.is_dh() ? model_.link(i).mass : model_.joint(i).inertial.mass; }
  Eigen::Matrix3d inertia(int i) const {
    return model_.is_dh() ? model_.link(i).inertia : model_.joint(i).inertial.inertia;
  }

  Kinematics kinematics(const Eigen::VectorXd& q) const {
    Kinematics k;
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    k.rot.push_back(Eigen::Matrix3d::Identity());
    k.com.push_back(Eigen::Vector3d::Zero());
    for (int i = 0; i < n_; ++i) {
      Eigen::Vector3d c;
      if (model_.is_dh()) {
        const LinkParameters& l = model_.link(i);
        k.axis.push_back(t.topLeftCorner<3, 3>().col(2));
        k.origin.push_back(t.topRightCorner<3, 1>());
        k.prismatic.push_back(false);
        t = t * dh_transform(q(i) + l.theta_offset, l.d, l.a, l.alpha);
        c = l.com;
      } else {
        const Joint& j = model_.joint(i);
        Eigen::Matrix4d origin = Eigen::Matrix4d::Identity();
        origin.topLeftCorner<3, 3>() = j.origin.rotation();
        origin.topRightCorner<3, 1>() = j.origin.translation();
        t = t * origin;
        const Eigen::Vector3d a = j.axis.normalized();
        k.axis.push_back(t.topLeftCorner<3, 3>() * a);
        k.origin.push_back(t.topRightCorner<3, 1>());
        k.prismatic.push_back(j.type == JointType::Prismatic);
        Eigen::Matrix4d motion = Eigen::Matrix4d::Identity();
        if (j.type == JointType::Prismatic) {
          motion.topRightCorner<3, 1>() = q(i) * a;
        } else {
          motion.topLeftCorner<3, 3>() = Eigen::AngleAxisd(q(i), a).toRotationMatrix();
        }
        t = t * motion;
        c = j.inertial.com;
      }
      k.rot.push_back(t.topLeftCorner<3, 3>());
      k.com.push_back(t.topLeftCorner<3, 3>() * c + t.topRightCorner<3, 1>());
    }
    return k;
  }

  Eigen::MatrixXd mass_matrix(const Eigen::VectorXd& q) const {
    const Kinematics k = kinematics(q);
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n_, n_);
    for (int i = 1; i <= n_; ++i) {
      Eigen::MatrixXd jv = Eigen::MatrixXd::Zero(3, n_), jw = Eigen::MatrixXd::Zero(3, n_);
      for (int j = 1; j <= i; ++j) {
        const Eigen::Vector3d z = k.axis[j - 1];
        if (k.prismatic[j - 1]) {
          jv.col(j - 1) = z;
          continue;
        }
        jw.col(j - 1) = z;
        const Eigen::Vector3d r = k.com[i] - k.origin[j - 1];
        jv.col(j - 1) = Eigen::Vector3d(z.y() * r.z() - z.z() * r.y(), z.z() * r.x() - z.x() * r.z(),
                                        z.x() * r.y() - z.y() * r.x());
      }
      const Eigen::Matrix3d iw = k.rot[i] * inertia(i - 1) * k.rot[i].transpose();
      m += mass(i - 1) * jv.transpose() * jv + jw.transpose() * iw * jw;
    }
    return m;
  }

  double potential(const Eigen::VectorXd& q) const {
    const Kinematics k = kinematics(q);
    double v = 0.0;
    for (int i = 1; i <= n_; ++i) v -= mass(i - 1) * model_.gravity().dot(k.com[i]);
    return v;
  }

  // Five-point central difference of f along joint j.
  template <class F>
  static auto derivative(const F& f, const Eigen::VectorXd& q, int j, double h = 1e-3) {
    auto at = [&](double s) {
      Eigen::VectorXd x = q;
      x(j) += s;
      return f(x);
    };
    using Result = std::decay_t<decltype(f(q))>;
    const Result d = ((at(-2 * h) - at(2 * h)) + 8.0 * (at(h) - at(-h))) / (12.0 * h);
    return d;
  }

  Eigen::VectorXd gravity(const Eigen::VectorXd& q) const {
    Eigen::VectorXd g(n_);
    for (int j = 0; j < n_; ++j) g(j) = derivative([&](const Eigen::VectorXd& x) { return potential(x); }, q, j);
    return g;
  }

  Eigen::VectorXd coriolis(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
    std::vector<Eigen::MatrixXd> dm;
    for (int k = 0; k < n_; ++k) {
      dm.push_back(derivative([&](const Eigen::VectorXd& x) -> Eigen::MatrixXd { return mass_matrix(x); }, q, k));
    }
    Eigen::VectorXd c = Eigen::VectorXd::Zero(n_);
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j)
        for (int k = 0; k < n_; ++k)
          c(i) += 0.5 * (dm[k](i, j) + dm[j](i, k) - dm[i](j, k)) * qd(j) * qd(k);
    return c;
  }

  Eigen::VectorXd torques(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) const {
    return mass_matrix(q) * qdd + coriolis(q, qd) + gravity(q);
  }

 private:
  const RobotModel& model_;
  int n_;
};

#ifdef DYNKERN_TEST_WITH_KDL
// The same robot as a KDL chain: joint RotZ at the segment root, tip frame
// Frame::DH(a, α, d, θ_offset) (KDL's standard, distal DH), inertia about the
// COM in the tip frame.
inline KDL::Chain kdl_chain(const RobotModel& model) {
  KDL::Chain chain;
  for (const LinkParameters& l : model.links()) {
    const Eigen::Matrix3d& in = l.inertia;
    chain.addSegment(KDL::Segment(
        KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(l.a, l.alpha, l.d, l.theta_offset),
        KDL::RigidBodyInertia(l.mass, KDL::Vector(l.com.x(), l.com.y(), l.com.z()),
                              KDL::RotationalInertia(in(0, 0), in(1, 1), in(2, 2), in(0, 1), in(0, 2), in(1, 2)))));
  }
  return chain;
}

inline KDL::Vector kdl_gravity(const RobotModel& model) {
  return KDL::Vector(model.gravity().x(), model.gravity().y(), model.gravity().z());
}
#endif

}  // namespace dynkern::test

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
