// The rigid-body torques of a robot file (dynkern JSON or URDF) at the states
// of a data set, against the data set's torques: per joint the normalised
// mean squared error and the correlation. docs/robot.md quotes it on the real
// Barrett WAM data.
//
//   robot_torques ROBOT DATA.csv [--friction]
//
// DATA.csv: q1..qN, qd1..qdN, qdd1..qddN, tau1..tauN (N the robot's joints).
// With --friction the robot's viscous and Coulomb friction are added. Exits 0
// on success, 1 on any failure (run by the test suite: examples/CMakeLists.txt).
#include <dynkern/dynkern.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4 || (argc == 4 && std::strcmp(argv[3], "--friction") != 0)) {
    std::fprintf(stderr, "usage: %s ROBOT DATA.csv [--friction]\n", argv[0]);
    return 1;
  }
  try {
    const dynkern::RobotModel robot = dynkern::load_robot(argv[1]);
    const dynkern::Dataset data = dynkern::read_dataset_csv(argv[2], dynkern::TauColumns::Required);
    const int n = robot.dof();
    if (data.dof != n) {
      std::fprintf(stderr, "%s has %d joints, the data %d\n", argv[1], n, data.dof);
      return 1;
    }
    dynkern::RneaWorkspace ws(robot);  // allocation-free from here on
    dynkern::Matrix predicted(data.size(), n);
    Eigen::VectorXd tau(n);
    for (dynkern::Index s = 0; s < data.size(); ++s) {
      const Eigen::VectorXd x = data.X.row(s).transpose();
      dynkern::rnea(robot, ws, x.head(n), x.segment(n, n), x.tail(n), tau);
      if (argc == 4) dynkern::add_friction_torques(robot, x.segment(n, n), tau);
      predicted.row(s) = tau.transpose();
    }
    for (int i = 0; i < n; ++i) {
      const Eigen::ArrayXd p = predicted.col(i).array() - predicted.col(i).mean();
      const Eigen::ArrayXd t = data.tau.col(i).array() - data.tau.col(i).mean();
      const double nmse = (predicted.col(i) - data.tau.col(i)).squaredNorm() / t.square().sum();
      const double corr = (p * t).sum() / std::sqrt(p.square().sum() * t.square().sum());
      std::printf("joint %d: nMSE %.3g  correlation %.3f\n", i + 1, nmse, corr);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "robot_torques: %s\n", e.what());
    return 1;
  }
}
