#include "dynkern/robot/random_robot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/robot/rnea.hpp"
#include "robot/streams.hpp"
#include "robot/trig.hpp"

namespace dynkern {

void RandomRobotOptions::validate() const {
  a.validate("a");
  alpha.validate("alpha");
  d.validate("d");
  theta_offset.validate("theta_offset");
  mass.validate("mass");
  if (!(mass.lo > 0.0)) throw_invalid("mass", "a range of values > 0", format_value(mass.lo) + "," + format_value(mass.hi));
  spread.validate("spread");
  if (!(spread.lo > 0.0)) {
    throw_invalid("spread", "a range of values > 0", format_value(spread.lo) + "," + format_value(spread.hi));
  }
  if (!std::isfinite(com_margin) || com_margin < 0.0) throw_invalid("com_margin", "a finite value >= 0", format_value(com_margin));
  viscous.validate("viscous");
  if (viscous.lo < 0.0) throw_invalid("viscous", "a range of values >= 0", format_value(viscous.lo) + "," + format_value(viscous.hi));
  coulomb.validate("coulomb");
  if (coulomb.lo < 0.0) throw_invalid("coulomb", "a range of values >= 0", format_value(coulomb.lo) + "," + format_value(coulomb.hi));
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(gravity(k))) throw_invalid("gravity", "finite components", format_value(gravity(k)));
  }
}

RobotModel random_robot(int dof, std::uint64_t seed, const RandomRobotOptions& options) {
  if (dof < 1) throw_invalid("dof", "an integer >= 1", std::to_string(dof));
  options.validate();
  Rng rng(seed, robot_streams::tag(robot_streams::kRobot, static_cast<std::uint64_t>(dof)));
  std::vector<LinkParameters> links(static_cast<std::size_t>(dof));
  for (LinkParameters& link : links) {
    link.a = options.a.draw(rng);
    link.alpha = options.alpha.draw(rng);
    link.d = options.d.draw(rng);
    link.theta_offset = options.theta_offset.draw(rng);
    link.mass = options.mass.draw(rng);
    // Origin i−1 seen from frame i is −p* = −(a, d sin α, d cos α); the link
    // lies in the box spanned by it and origin i (0), widened by the margin.
    double sa = 0.0, ca = 0.0;
    detail::sincos(link.alpha, sa, ca);
    const double p[3] = {link.a, link.d * sa, link.d * ca};
    for (int k = 0; k < 3; ++k) {
      const Range box{std::min(-p[k], 0.0) - options.com_margin, std::max(-p[k], 0.0) + options.com_margin};
      link.com(k) = box.draw(rng);
    }
    double second[3];
    for (double& s : second) {
      const double spread = options.spread.draw(rng);
      s = link.mass * spread * spread;
    }
    const Eigen::Vector3d principal(second[1] + second[2], second[0] + second[2], second[0] + second[1]);
    // Uniform random rotation (Shoemake 1992): unit quaternion from three uniforms.
    const double u1 = rng.uniform();
    const double u2 = rng.uniform();
    const double u3 = rng.uniform();
    const double two_pi = 2.0 * std::numbers::pi;
    const double r1 = std::sqrt(1.0 - u1);
    const double r2 = std::sqrt(u1);
    double s2 = 0.0, c2 = 0.0, s3 = 0.0, c3 = 0.0;
    detail::sincos(two_pi * u2, s2, c2);
    detail::sincos(two_pi * u3, s3, c3);
    const double qx = r1 * s2;
    const double qy = r1 * c2;
    const double qz = r2 * s3;
    const double qw = r2 * c3;
    Eigen::Matrix3d rot;
    rot << 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw),  //
        2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw),     //
        2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy);
    const Eigen::Matrix3d inertia = rot * principal.asDiagonal() * rot.transpose();
    link.inertia = 0.5 * (inertia + inertia.transpose());
    link.viscous = options.viscous.draw(rng);
    link.coulomb = options.coulomb.draw(rng);
  }
  if (options.friction_scaling == FrictionScaling::Absolute) return RobotModel(std::move(links), options.gravity);

  // Relative friction: scale β, γ by each joint's rigid-body torque range over
  // probe states drawn from the same stream.
  const RobotModel rigid(links, options.gravity);
  RneaWorkspace ws(rigid);
  const std::size_t n = static_cast<std::size_t>(dof);
  std::vector<double> q(n), qd(n), qdd(n), tau(n), reference(n, 0.0);
  const Range probe_q{-std::numbers::pi, std::numbers::pi}, probe_qd{-2.0, 2.0}, probe_qdd{-4.0, 4.0};
  constexpr int kProbes = 256;
  for (int p = 0; p < kProbes; ++p) {
    for (double& v : q) v = probe_q.draw(rng);
    for (double& v : qd) v = probe_qd.draw(rng);
    for (double& v : qdd) v = probe_qdd.draw(rng);
    rnea(rigid, ws, q.data(), qd.data(), qdd.data(), tau.data());
    for (std::size_t i = 0; i < n; ++i) reference[i] = std::max(reference[i], std::abs(tau[i]));
  }
  constexpr double kReferenceVelocity = 2.0;  // rad/s
  for (std::size_t i = 0; i < n; ++i) {
    const double r = reference[i] > 0.0 ? reference[i] : 1.0;
    links[i].viscous *= r / kReferenceVelocity;
    links[i].coulomb *= r;
  }
  return RobotModel(std::move(links), options.gravity);
}

}  // namespace dynkern
