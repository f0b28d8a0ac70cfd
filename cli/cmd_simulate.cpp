// dynkern simulate: data sets of random or given serial robots (docs/robot.md).
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"
#include "dynkern/core/resources.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/robot/dataset.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/robot_file.hpp"
#include "dynkern/robot/robot_json.hpp"
#include "dynkern/robot/robot_urdf.hpp"
#include "files.hpp"
#include "robot_options.hpp"

namespace dynkern::cli {

namespace {

// Sinusoids per joint and trajectory: beyond this a trajectory costs more
// than a millisecond per sample and sample and says nothing new.
constexpr int kMaxHarmonics = 10000;

struct SimulateArgs {
  int dof = 0;
  long long samples = 0;
  std::uint64_t seed = 0;
  RobotOptions robot;
  std::uint64_t robot_seed = 0;
  std::string robot_out;
  bool friction = false;
  bool normalize = false;
  double noise = 0.0;
  bool trajectory = false;
  int harmonics = 0;
  std::string band;
  double rate = 0.0;
  int count = 0;
  std::string q_range, qd_range, qdd_range;
  std::string out, clean_out;
  int threads = 0;
  // Which options were given.
  CLI::Option *dof_opt, *samples_opt, *seed_opt, *robot_seed_opt, *out_opt;
  CLI::Option *harmonics_opt, *band_opt, *rate_opt, *count_opt;
};

// "lo,hi" → Range; `option` names the flag in errors.
Range parse_range(const std::string& text, const std::string& option) {
  const auto comma = text.find(',');
  auto number = [&](std::string_view s, double& v) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    const NumberParse r = parse_number(s, v);
    if (r == NumberParse::Underflow || r == NumberParse::Overflow) throw InvalidArgument(option + ": " + number_error(r, s));
    return r == NumberParse::Ok;
  };
  Range range;
  if (comma == std::string::npos ||
      !number(std::string_view(text).substr(0, comma), range.lo) ||
      !number(std::string_view(text).substr(comma + 1), range.hi)) {
    throw_invalid(option, "lo,hi (two numbers separated by a comma)", "'" + echo_input(text) + "'");
  }
  return range;
}

// A given --q-range (etc.), checked; nullopt when not given.
std::optional<Range> given_range(const std::string& text, const char* option) {
  if (text.empty()) return std::nullopt;
  const Range range = parse_range(text, option);
  range.validate(option, false);
  return range;
}

// A given range replaces the robot's per-joint defaults for every joint.
void set_range(const std::optional<Range>& given, Range& range, std::vector<Range>& joints) {
  if (!given) return;
  range = *given;
  joints.clear();
}

// The sampling options given on the command line: ranges (per-joint
// defaults come from the robot) and the sampling mode.
struct GivenSampling {
  std::optional<Range> q, qd, qdd;
  SamplingMode mode = SamplingMode::Uniform;
  TrajectoryOptions trajectory;
};

// The options, checked before any file is touched; returns the given sampling options.
GivenSampling check_options(const SimulateArgs& a) {
  if (a.out_opt->count() == 0) throw_invalid("--out", "the output data file (required)", "nothing");
  if (a.samples_opt->count() == 0) throw_invalid("--samples", "the number of samples (required)", "nothing");
  if (a.seed_opt->count() == 0) throw_invalid("--seed", "the seed of the states and the noise (required)", "nothing");
  const bool from_file = has_robot(a.robot);
  const bool from_seed = a.robot_seed_opt->count() > 0;
  if (from_file && from_seed) {
    throw_invalid("--robot", "either --robot or --robot-seed",
                  "both ('" + a.robot.robot + "' and seed " + std::to_string(a.robot_seed) + ")");
  }
  if (!from_file && !(a.robot.base_link.empty() && a.robot.tip_link.empty())) load_robot_option(a.robot);  // throws
  if (!from_file && !from_seed) throw_invalid("--robot-seed", "--robot-seed R or --robot FILE", "neither");
  if (a.samples < 1) throw_invalid("--samples", "an integer >= 1", std::to_string(a.samples));
  if (a.dof_opt->count() > 0 && (a.dof < 1 || a.dof > kMaxJoints)) {
    throw_invalid("--dof", "an integer in [1, " + std::to_string(kMaxJoints) + "]", std::to_string(a.dof));
  }
  if (from_seed && a.dof_opt->count() == 0) throw_invalid("--dof", "the number of joints (required with --robot-seed)", "nothing");
  if (!std::isfinite(a.noise) || a.noise < 0.0) {
    throw_invalid("--noise", "a finite standard deviation >= 0", format_value(a.noise));
  }
  if (a.normalize && is_urdf_path(a.robot_out)) {
    throw_invalid("--robot-out", "a .json file (a URDF cannot hold the torque_scale of --normalize)", "'" + a.robot_out + "'");
  }
  GivenSampling sampling;
  sampling.q = given_range(a.q_range, "--q-range");
  sampling.qd = given_range(a.qd_range, "--qd-range");
  sampling.qdd = given_range(a.qdd_range, "--qdd-range");
  for (const CLI::Option* o : {a.harmonics_opt, a.band_opt, a.rate_opt, a.count_opt}) {
    if (o->count() > 0 && !a.trajectory) throw_invalid(o->get_name(), "--trajectory as well", "no --trajectory");
  }
  if (a.trajectory) {
    sampling.mode = SamplingMode::Trajectory;
    TrajectoryOptions& t = sampling.trajectory;
    if (a.harmonics_opt->count() > 0) {
      if (a.harmonics < 1 || a.harmonics > kMaxHarmonics) {
        throw_invalid("--trajectory-harmonics", "an integer in [1, " + std::to_string(kMaxHarmonics) + "]",
                      std::to_string(a.harmonics));
      }
      t.harmonics = a.harmonics;
    }
    if (!a.band.empty()) t.band = parse_range(a.band, "--trajectory-band");
    if (a.rate_opt->count() > 0) t.rate = a.rate;
    if (a.count_opt->count() > 0) t.count = a.count;
  }
  return sampling;
}

// Memory of the run, checked before it starts: the simulated states and
// torques (3N + N + N clean per sample), the 4N-column copy each data file
// is written from, the formatted text of one batch of rows, and each
// thread's trajectory terms.
void check_memory(const SimulateArgs& a, int dof, const StateSampling& sampling) {
  const double n = static_cast<double>(a.samples);
  const double N = static_cast<double>(dof);
  double bytes = 8.0 * n * 9.0 * N + 64.0 * 2048.0 * 100.0 * N;
  if (sampling.mode == SamplingMode::Trajectory) {
    bytes += 24.0 * N * static_cast<double>(sampling.trajectory.harmonics) * static_cast<double>(num_threads() + 1);
  }
  require_memory("simulate --samples " + std::to_string(a.samples) + " with N = " + std::to_string(dof) + " joints",
                 bytes);
}

// The robot of --robot (checked for simulation) or of --robot-seed.
RobotModel simulated_robot(const SimulateArgs& a) {
  if (!has_robot(a.robot)) return random_robot(a.dof, a.robot_seed);
  RobotModel robot = load_robot_option(a.robot);
  try {
    robot.check_physical();  // a URDF's links are only checked for simulation
  } catch (const InvalidArgument& e) {
    throw DataError(a.robot.robot + ": " + e.what());
  }
  if (a.dof_opt->count() > 0 && a.dof != robot.dof()) {
    throw_invalid("--dof", std::to_string(robot.dof()) + " (the joints of '" + a.robot.robot + "')", std::to_string(a.dof));
  }
  return robot;
}

void run_simulate(const SimulateArgs& a) {
  const GivenSampling given = check_options(a);
  CommandFiles()
      .input("--robot", a.robot.robot)
      .output("--out", a.out)
      .output("--clean-out", a.clean_out)
      .output("--robot-out", a.robot_out)
      .check();
  apply_threads(a.threads);

  RobotModel robot = simulated_robot(a);
  // Per-joint ranges from the robot's limits and joint types; a given range
  // applies to every joint.
  StateSampling sampling = joint_sampling(robot);
  set_range(given.q, sampling.q, sampling.q_joints);
  set_range(given.qd, sampling.qd, sampling.qd_joints);
  set_range(given.qdd, sampling.qdd, sampling.qdd_joints);
  sampling.mode = given.mode;
  sampling.trajectory = given.trajectory;
  check_memory(a, robot.dof(), sampling);

  SimulationOptions options;
  options.friction = a.friction;
  options.normalize = a.normalize;
  options.noise = a.noise;
  SimulatedData sim = simulate(robot, static_cast<Index>(a.samples), a.seed, sampling, options);
  const std::string overflow =
      "the magnitudes of the robot's parameters, the gravity, the state ranges or --noise overflow a double";
  const std::vector<std::string> columns = dataset_header(robot.dof(), true);
  const std::vector<std::string> taus(columns.end() - robot.dof(), columns.end());
  require_finite(sim.data.X, columns, "the simulated states", overflow);
  require_finite(sim.clean_tau, taus, "the simulated torques", overflow);
  require_finite(sim.data.tau, taus, "the simulated torques with noise", overflow);
  if (a.normalize && !sim.scale_from_robot) robot.set_torque_scale(sim.torque_scale, a.friction);

  // All files or none: each is written to its temporary file, then all are renamed.
  AtomicOutputFile out(a.out);
  write_dataset_csv(out.stream(), sim.data);
  std::optional<AtomicOutputFile> clean_out, robot_out;
  if (!a.clean_out.empty()) {
    Dataset clean;
    clean.dof = sim.data.dof;
    clean.X = std::move(sim.data.X);
    clean.tau = std::move(sim.clean_tau);
    clean_out.emplace(a.clean_out);
    write_dataset_csv(clean_out->stream(), clean);
  }
  if (!a.robot_out.empty()) {
    robot_out.emplace(a.robot_out);
    robot_out->stream() << (is_urdf_path(a.robot_out) ? robot_to_urdf(robot) : robot_to_json(robot));
  }
  commit_all({&out, clean_out ? &*clean_out : nullptr, robot_out ? &*robot_out : nullptr});
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Generate a data set of a random or given serial robot (DH JSON or URDF; revolute, continuous and prismatic "
      "joints): states, recursive Newton-Euler torques, "
      "optional friction, normalisation and Gaussian noise (docs/robot.md).");
  SimulateArgs& a = *args;
  a.dof_opt = cmd->add_option("--dof", a.dof, "Number of joints N (required with --robot-seed; must match --robot)");
  a.samples_opt = cmd->add_option("--samples", a.samples, "Number of samples n (required)");
  a.seed_opt = cmd->add_option("--seed", a.seed, "Seed of the states and the noise, an integer in [0, 2^64) (required)");
  add_robot_options(cmd, a.robot, "Robot file to simulate: dynkern JSON or URDF (told apart by content)");
  a.robot_seed_opt = cmd->add_option("--robot-seed", a.robot_seed, "Seed of a random robot, an integer in [0, 2^64) (with --dof)");
  cmd->add_option("--robot-out", a.robot_out,
                  "Write the robot (with its torque_scale under --normalize) to this file: URDF when it ends in .urdf, "
                  "dynkern JSON otherwise");
  cmd->add_flag("--friction", a.friction, "Add viscous*qd + coulomb*sign(qd) to the torques");
  cmd->add_flag("--normalize", a.normalize,
                "Divide each joint's torques by a scale: the robot file's torque_scale if it has one, otherwise "
                "the largest |noise-free tau| of that joint over these samples");
  cmd->add_option("--noise", a.noise, "Standard deviation of Gaussian noise added after normalising "
                                      "(normalised units with --normalize, N*m otherwise; default 0)");
  cmd->add_flag("--trajectory", a.trajectory, "Sample smooth trajectories (sums of sinusoids) instead of i.i.d. states");
  a.harmonics_opt = cmd->add_option("--trajectory-harmonics", a.harmonics, "Sinusoids per joint (default 5)");
  a.band_opt = cmd->add_option("--trajectory-band", a.band, "Frequency band fmin,fmax in Hz (default 0.1,1)");
  a.rate_opt = cmd->add_option("--trajectory-rate", a.rate, "Samples per second of each trajectory (default 100)");
  a.count_opt = cmd->add_option("--trajectory-count", a.count,
                                "Independent trajectories, interleaved row by row (default 1)");
  cmd->add_option("--q-range", a.q_range,
                  "Joint positions lo,hi for every joint, rad or m (default: each joint's position limits where it "
                  "has them, else -3.141592653589793,3.141592653589793 rad, -0.5,0.5 m)");
  cmd->add_option("--qd-range", a.qd_range,
                  "Joint velocities lo,hi for every joint, rad/s or m/s (default -2,2 rad/s, -0.5,0.5 m/s, within "
                  "each joint's velocity limit)");
  cmd->add_option("--qdd-range", a.qdd_range,
                  "Joint accelerations lo,hi for every joint, rad/s^2 or m/s^2 (default -4,4 rad/s^2, -1,1 m/s^2)");
  a.out_opt = cmd->add_option("--out", a.out, "Output data set CSV: q1..qN,qd1..qdN,qdd1..qddN,tau1..tauN (required; '-': standard output)");
  cmd->add_option("--clean-out", a.clean_out, "Also write the same states with the noise-free torques to this CSV");
  cmd->add_option("--threads", a.threads, "Threads (default: all cores; results do not depend on it)");
  cmd->footer(
      "The states (and the noise) depend only on --seed, N, the ranges and the sampling mode; the robot only on "
      "--robot-seed and N, or on the file. A train and a test set of one robot are two calls with the same robot "
      "and different seeds. To normalise a test set like its training set, write the training robot with "
      "--robot-out and generate the test set with --robot that file and --normalize: its stored torque_scale is "
      "reused (and must have been computed with the same --friction setting).\n"
      "Example: dynkern simulate --dof 3 --robot-seed 1 --seed 10 --samples 5000 --friction --normalize "
      "--noise 0.05 --robot-out robot.json --out train.csv --clean-out train_clean.csv");
  cmd->callback([args] { run_simulate(*args); });
}

}  // namespace dynkern::cli
