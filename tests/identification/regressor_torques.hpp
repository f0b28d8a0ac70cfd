#pragma once
// Torques Y(q, q̇, q̈)·π of every row of a data set through the robot
// module's regressor, and the relative RMS error of predictions: shared by
// the identification and the `dynkern identify` tests.
#include <Eigen/Dense>
#include <cmath>

#include "dynkern/core/types.hpp"
#include "dynkern/robot/regressor.hpp"
#include "dynkern/robot/rnea.hpp"

namespace dynkern::testing {

inline Matrix regressor_torques(const RobotModel& robot, const Matrix& x, const Vector& pi) {
  const int n = robot.dof();
  RneaWorkspace ws(robot);
  Matrix y(n, parameter_count(n)), tau(x.rows(), n);
  for (Index s = 0; s < x.rows(); ++s) {
    const Eigen::RowVectorXd r = x.row(s);
    regressor(robot, ws, r.segment(0, n).transpose(), r.segment(n, n).transpose(), r.segment(2 * n, n).transpose(), y);
    tau.row(s) = (y * pi).transpose();
  }
  return tau;
}

// ‖predicted − tau‖_F / ‖tau‖_F.
inline double relative_rms(const Matrix& predicted, const Matrix& tau) { return (predicted - tau).norm() / tau.norm(); }

}  // namespace dynkern::testing
