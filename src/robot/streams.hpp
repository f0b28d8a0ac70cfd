#pragma once
// Stream indices of the simulator's random numbers: a purpose tag in the top
// byte keeps the robot, the states, the noise and the trajectory parameters
// on different streams even when the robot seed equals the state seed.
#include <cstdint>

namespace dynkern::robot_streams {

constexpr std::uint64_t tag(std::uint64_t purpose, std::uint64_t index) { return (purpose << 56) | index; }

constexpr std::uint64_t kRobot = 1;       // index: dof
constexpr std::uint64_t kState = 2;       // index: sample
constexpr std::uint64_t kNoise = 3;       // index: sample
constexpr std::uint64_t kTrajectory = 4;  // index: trajectory

}  // namespace dynkern::robot_streams
