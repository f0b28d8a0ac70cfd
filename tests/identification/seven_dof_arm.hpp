#pragma once
// The 7-DOF arm with friction of the identification and physics-mean tests:
// 500 noise-free samples of 5 slow trajectories for training, and new
// trajectories at 3× the speed (frequencies ×3, velocity and acceleration
// ranges ×3 and ×9) for testing.
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"

namespace dynkern::testing {

struct SevenDofArm {
  RobotModel robot = random_robot(7, 21);
  SimulatedData train, fast;
  explicit SevenDofArm(Index fast_samples = 2000) {
    SimulationOptions sim;
    sim.friction = true;
    StateSampling slow;
    slow.mode = SamplingMode::Trajectory;
    slow.trajectory.count = 5;
    slow.trajectory.rate = 20.0;
    train = simulate(robot, 500, 22, slow, sim);
    StateSampling quick = slow;
    quick.trajectory.band = {0.3, 3.0};
    quick.qd = {-6.0, 6.0};
    quick.qdd = {-36.0, 36.0};
    fast = simulate(robot, fast_samples, 23, quick, sim);
  }
};

}  // namespace dynkern::testing
