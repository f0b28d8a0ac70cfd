#include "dynkern/robot/robot.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "dynkern/core/error.hpp"
#include "robot/trig.hpp"

namespace dynkern {

namespace {

std::string link_field(int index, const char* field) {
  return "link " + std::to_string(index) + ": " + field;
}

void check_finite(double value, int index, const char* field) {
  if (!std::isfinite(value)) throw_invalid(link_field(index, field), "a finite value", format_value(value));
}

void check_nonnegative(double value, int index, const char* field) {
  if (!std::isfinite(value) || value < 0.0) {
    throw_invalid(link_field(index, field), "a finite value >= 0", format_value(value));
  }
}

std::string format_triple(double x, double y, double z) {
  return "(" + format_value(x) + ", " + format_value(y) + ", " + format_value(z) + ")";
}

RneaLinkConstants derive_constants(const LinkParameters& link) {
  RneaLinkConstants k{};
  detail::sincos(link.alpha, k.sin_alpha, k.cos_alpha);
  k.px = link.a;
  k.py = link.d * k.sin_alpha;
  k.pz = link.d * k.cos_alpha;
  k.theta_offset = link.theta_offset;
  k.mass = link.mass;
  const Eigen::Vector3d& c = link.com;
  k.hx = link.mass * c.x();
  k.hy = link.mass * c.y();
  k.hz = link.mass * c.z();
  // Parallel-axis theorem: inertia about the frame origin.
  const Eigen::Matrix3d ic = 0.5 * (link.inertia + link.inertia.transpose());
  const Eigen::Matrix3d io = ic + link.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  k.ixx = io(0, 0);
  k.iyy = io(1, 1);
  k.izz = io(2, 2);
  k.ixy = io(0, 1);
  k.ixz = io(0, 2);
  k.iyz = io(1, 2);
  return k;
}

}  // namespace

void validate_link(const LinkParameters& link, int index) {
  check_finite(link.a, index, "a");
  check_finite(link.alpha, index, "alpha");
  check_finite(link.d, index, "d");
  check_finite(link.theta_offset, index, "theta_offset");
  if (!std::isfinite(link.mass) || link.mass <= 0.0) {
    throw_invalid(link_field(index, "mass"), "a finite value > 0", format_value(link.mass));
  }
  for (int r = 0; r < 3; ++r) {
    if (!std::isfinite(link.com(r))) {
      throw_invalid(link_field(index, "com"), "finite coordinates",
                    format_triple(link.com.x(), link.com.y(), link.com.z()));
    }
  }
  const Eigen::Matrix3d& in = link.inertia;
  double scale = 0.0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(in(r, c))) {
        throw_invalid(link_field(index, "inertia"), "finite entries",
                      format_value(in(r, c)) + " at row " + std::to_string(r + 1) + ", column " +
                          std::to_string(c + 1));
      }
      scale = std::max(scale, std::abs(in(r, c)));
    }
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = r + 1; c < 3; ++c) {
      if (std::abs(in(r, c) - in(c, r)) > 1e-9 * scale) {
        throw_invalid(link_field(index, "inertia"), "a symmetric matrix",
                      "I(" + std::to_string(r + 1) + "," + std::to_string(c + 1) + ") = " + format_value(in(r, c)) +
                          " but I(" + std::to_string(c + 1) + "," + std::to_string(r + 1) +
                          ") = " + format_value(in(c, r)));
      }
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (in + in.transpose()), Eigen::EigenvaluesOnly);
  const Eigen::Vector3d p = eig.eigenvalues();  // ascending
  const std::string moments = "principal moments " + format_triple(p(0), p(1), p(2));
  if (!(p(0) > 0.0)) {
    throw_invalid(link_field(index, "inertia"), "a positive definite matrix", moments);
  }
  if (p(2) > p(0) + p(1) + 1e-9 * (p(0) + p(1) + p(2))) {
    throw_invalid(link_field(index, "inertia"),
                  "principal moments satisfying the triangle inequality (largest <= sum of the other two)",
                  moments);
  }
  check_nonnegative(link.viscous, index, "viscous");
  check_nonnegative(link.coulomb, index, "coulomb");
}

RobotModel::RobotModel(std::vector<LinkParameters> links, const Eigen::Vector3d& gravity)
    : links_(std::move(links)), gravity_(gravity) {
  if (links_.empty()) throw_invalid("links", "at least one link", "none");
  for (int r = 0; r < 3; ++r) {
    if (!std::isfinite(gravity_(r))) {
      throw_invalid("gravity", "finite components", format_triple(gravity_.x(), gravity_.y(), gravity_.z()));
    }
  }
  constants_.reserve(links_.size());
  for (std::size_t i = 0; i < links_.size(); ++i) {
    validate_link(links_[i], static_cast<int>(i) + 1);
    constants_.push_back(derive_constants(links_[i]));
  }
}

void RobotModel::set_torque_scale(std::vector<double> scale, std::optional<bool> with_friction) {
  if (!scale.empty()) {
    if (static_cast<int>(scale.size()) != dof()) {
      throw_invalid("torque_scale", std::to_string(dof()) + " entries (one per joint)", std::to_string(scale.size()));
    }
    for (std::size_t i = 0; i < scale.size(); ++i) {
      if (!std::isfinite(scale[i]) || scale[i] <= 0.0) {
        throw_invalid("torque_scale[" + std::to_string(i + 1) + "]", "a finite value > 0", format_value(scale[i]));
      }
    }
  }
  torque_scale_friction_ = scale.empty() ? std::nullopt : with_friction;
  torque_scale_ = std::move(scale);
}

void add_friction_torques(const RobotModel& model, const VectorCRef& qd, Eigen::Ref<Vector> tau) {
  const int n = model.dof();
  if (qd.size() != n) throw_invalid("qd", std::to_string(n) + " entries", std::to_string(qd.size()));
  if (tau.size() != n) throw_invalid("tau", std::to_string(n) + " entries", std::to_string(tau.size()));
  for (int i = 0; i < n; ++i) {
    const LinkParameters& l = model.link(i);
    const double v = qd(i);
    const double sign = v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
    tau(i) += l.viscous * v + l.coulomb * sign;
  }
}

}  // namespace dynkern
