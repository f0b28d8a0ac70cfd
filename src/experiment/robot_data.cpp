#include "experiment/robot_data.hpp"

#include "dynkern/core/random.hpp"
#include "dynkern/robot/random_robot.hpp"

namespace dynkern::experiment_detail {

namespace {

// The random quantities of a robot, each its own stream of the experiment seed.
enum class Purpose : std::uint64_t { Robot = 0, TrainStates = 1, TestStates = 2, Folds = 3 };

std::uint64_t derived_seed(std::uint64_t seed, int dof, int robot, Purpose purpose) {
  return Rng(seed, static_cast<std::uint64_t>(dof) * 1000003ULL + static_cast<std::uint64_t>(robot) * 16ULL +
                       static_cast<std::uint64_t>(purpose))
      .next_u64();
}

}  // namespace

RobotData simulate_robot(const ExperimentConfig& config, int dof, int robot) {
  const RobotModel robot_model = random_robot(dof, derived_seed(config.seed, dof, robot, Purpose::Robot));
  const std::uint64_t train_seed = derived_seed(config.seed, dof, robot, Purpose::TrainStates);
  const std::uint64_t test_seed = derived_seed(config.seed, dof, robot, Purpose::TestStates);
  RobotData data;
  data.dof = dof;
  data.robot = robot;
  data.fold_seed = derived_seed(config.seed, dof, robot, Purpose::Folds);
  for (Condition c : config.conditions) {
    SimulationOptions so;
    so.friction = c == Condition::FrictionNoise;
    so.normalize = true;
    so.noise = c == Condition::FrictionNoise ? config.noise : 0.0;
    RobotModel r = robot_model;
    ConditionData d;
    d.train = simulate(r, config.train, train_seed, StateSampling{}, so);
    r.set_torque_scale(d.train.torque_scale, so.friction);  // the test set is normalised like the training set
    d.test = simulate(r, config.test, test_seed, StateSampling{}, so);
    data.conditions.push_back(std::move(d));
  }
  const Index n = data.X().rows();
  data.Y.resize(n, dof * static_cast<Index>(data.conditions.size()));
  for (std::size_t c = 0; c < data.conditions.size(); ++c) {
    data.Y.middleCols(static_cast<Index>(c) * dof, dof) = data.conditions[c].train.data.tau;
  }
  return data;
}

}  // namespace dynkern::experiment_detail
