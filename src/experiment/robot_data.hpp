#pragma once
// The experiment's data-set builder: one random robot and its simulated
// training and test sets under every condition (SPEC §5).

#include <cstdint>
#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/experiment/experiment.hpp"
#include "dynkern/robot/dataset.hpp"

namespace dynkern::experiment_detail {

/// One condition's data of a robot.
struct ConditionData {
  SimulatedData train;
  SimulatedData test;  ///< normalised with the training set's torque scale
};

/// One robot's data: the conditions share their states, so one
/// cross-validation on the stacked targets `Y` serves them all.
struct RobotData {
  int dof = 0;
  int robot = 0;                            ///< 1-based, as in results.csv
  std::vector<ConditionData> conditions;    ///< in the order of `ExperimentConfig::conditions`
  Matrix Y;                                 ///< the conditions' training targets side by side (n × N·conditions)
  std::uint64_t fold_seed = 0;              ///< the cross-validation's fold partition seed

  /// The training inputs, shared by the conditions (n × 3N).
  const Matrix& X() const { return conditions.front().train.data.X; }
};

/// Simulates robot `robot` (1-based) of `dof` joints: the robot, its states,
/// noise and fold seed all derive from `config.seed` (stream (dof, robot,
/// purpose)), so a resumed run rebuilds the same data. O(n·N) time and memory.
RobotData simulate_robot(const ExperimentConfig& config, int dof, int robot);

}  // namespace dynkern::experiment_detail
