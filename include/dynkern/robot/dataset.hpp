#pragma once
/// \file
/// Simulated data sets (SPEC §4): states from a `StateSampler`, torques by
/// the recursive Newton–Euler algorithm plus optional friction, optional
/// per-joint normalisation, optional Gaussian measurement noise.

#include <cstdint>
#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/robot/robot.hpp"
#include "dynkern/robot/sampling.hpp"

namespace dynkern {

/// What goes into the torques.
struct SimulationOptions {
  /// Add the robot's friction b_i·q̇_i + c_i·sign(q̇_i) (and offsets o_i) to
  /// the rigid-body torques.
  bool friction = false;
  /// Divide each joint's torques by a per-joint scale (SPEC §4): the robot's
  /// stored `torque_scale` when it has one, otherwise the largest |τ_i| of
  /// the noise-free torques (friction included when on) over the generated
  /// samples (1 for a joint whose torques are all 0). Values then lie in
  /// [−1, 1] when the scale comes from these samples.
  bool normalize = false;
  /// Standard deviation of zero-mean Gaussian noise added to the torques
  /// after normalising: in normalised units with `normalize`, in N·m
  /// otherwise (≥ 0; 0 = no noise).
  double noise = 0.0;

  /// Throws `InvalidArgument` unless noise is finite and ≥ 0.
  void validate() const;
};

/// A generated data set.
struct SimulatedData {
  /// States and torques as they go to the data file: noisy (when noise > 0)
  /// and normalised (when normalising).
  Dataset data;
  /// The noise-free torques of the same states, normalised like `data.tau`.
  Matrix clean_tau;
  /// The per-joint scale the torques were divided by (N·m); empty when not
  /// normalising.
  std::vector<double> torque_scale;
  /// Whether `torque_scale` was the robot's stored one (true) or computed
  /// from these samples (false).
  bool scale_from_robot = false;
};

/// Generates n samples of `robot`. Sample s's state depends only on (seed,
/// s, dof, sampling), its noise only on (seed, s) through a stream separate
/// from the states' (so the noise-free and the noisy sets of one seed share
/// their states), and the robot only on itself: the result is bitwise the
/// same at every thread count. Work is parallel over samples (OpenMP), each
/// thread with its own `RneaWorkspace`.
///
/// With `normalize` and a robot that has a stored scale, the stored scale is
/// used, so that a test set is normalised exactly like the training set it
/// was saved from; a stored scale that records whether it included friction
/// must agree with `options.friction` (`InvalidArgument` otherwise).
/// Throws `InvalidArgument` for n < 1, a robot with no links, a robot whose
/// mass properties are not physical (`RobotModel::check_physical`: a URDF or
/// an identified robot may load without them) or invalid options. O(n·N)
/// time, O(n·N) memory.
SimulatedData simulate(const RobotModel& robot, Index n, std::uint64_t seed, const StateSampling& sampling,
                       const SimulationOptions& options);

}  // namespace dynkern
