#pragma once
// Internal helpers shared by the robot model, its parameter vector and the
// file readers: standard parameters of an inertial and the constants of a
// general-chain joint. Include only from src/robot/ (-ffp-contract=off).
#include <cmath>
#include <string>

#include "dynkern/robot/robot.hpp"

namespace dynkern::detail {

// The Coulomb friction shape s(v): sign(v) (sign(0) = 0) for eps = 0,
// tanh(v / eps) for eps > 0.
inline double coulomb_shape(double v, double eps) {
  return eps > 0.0 ? std::tanh(v / eps) : (v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0));
}

// π_i = [m, m c, I_o (xx, xy, xz, yy, yz, zz)] of an inertial, with I_o the
// inertia about the frame origin (parallel-axis theorem; I_c symmetrised).
void standard_parameters(const Inertial& inertial, double* pi);

// The inertial whose standard parameters are pi (see
// RobotModel::with_parameters for m = 0).
Inertial inertial_of_parameters(const double* pi);

// The constants of joint j with link standard parameters pi (10 values).
RneaJointConstants joint_constants(const Joint& j, const double* pi);

// The whole content of a file; IoError "cannot read '<path>'" otherwise.
std::string read_text_file(const std::string& path);
// Writes `text` to `path` atomically (AtomicOutputFile).
void write_text_file(const std::string& path, const std::string& text);

// "link 3" or "link 3 (forearm)": how messages name link `index` (1-based).
std::string link_label(int index, const std::string& name);

// Throws InvalidArgument "<where>: <field>: ..." unless mass > 0, com
// finite, inertia finite, symmetric (1e-9 relative), positive definite and
// satisfying the triangle inequality (1e-9 relative).
void check_mass_properties(double mass, const Eigen::Vector3d& com, const Eigen::Matrix3d& inertia,
                           const std::string& where);

}  // namespace dynkern::detail
