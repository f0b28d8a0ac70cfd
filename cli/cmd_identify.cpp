// dynkern identify: a robot's inertial and friction parameters from a data
// set (docs/identification.md).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>

#include "commands.hpp"
#include "common.hpp"
#include "files.hpp"
#include "mean_options.hpp"
#include "robot_options.hpp"
#include "dynkern/core/error.hpp"
#include "dynkern/identification/identify.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "dynkern/io/csv.hpp"
#include "dynkern/robot/robot_urdf.hpp"

namespace dynkern::cli {

namespace {

struct IdentifyArgs {
  std::string data;
  RobotOptions robot;
  std::string out;
  std::string urdf_out;
  MeanArgs mean;
  int threads = 0;
};

IdentifyOptions parse_options(const IdentifyArgs& a) { return identify_options(a.mean); }

void print_summary(const Identification& id, double seconds) {
  const ParameterFit& f = id.fit;
  const auto rms = [&](double rss) { return short_number(std::sqrt(rss / static_cast<double>(id.samples * id.dof))); };
  std::printf("identify: %ld samples, N = %d: %s\n", static_cast<long>(id.samples), id.dof,
              describe_identification(id).c_str());
  std::printf("identify: residual rms %s (least squares %s); %.3f s\n", rms(f.residual_sum_of_squares).c_str(),
              rms(f.least_squares.residual_sum_of_squares).c_str(), seconds);
}

void run_identify(const IdentifyArgs& a) {
  apply_threads(a.threads);
  const IdentifyOptions options = parse_options(a);
  CommandFiles()
      .input("--data", a.data)
      .input("--robot", a.robot.robot)
      .output("--out", a.out)
      .output("--urdf-out", a.urdf_out)
      .check();
  const RobotModel robot = load_robot_option(a.robot);
  const Dataset data = read_dataset_csv(a.data, TauColumns::Required);
  require_robot_dof(a.robot, robot, data.dof, "the N of " + a.data);
  Stopwatch clock;
  const Identification id = identify(robot, data, options);
  const double seconds = clock.seconds();
  if (id.status != Status::Successful && id.status != Status::NotConverging) {
    throw InvalidArgument(a.data + ": identification failed: " + id.message);
  }
  if (id.status == Status::NotConverging) std::fprintf(stderr, "dynkern identify: warning: %s\n", id.message.c_str());
  // Render everything before writing anything: nothing is left half-written.
  const std::string json = identification_to_json(id);
  const std::string urdf = a.urdf_out.empty() ? std::string() : robot_to_urdf(id.robot);
  AtomicOutputFile out(a.out);
  out.stream() << json;
  std::unique_ptr<AtomicOutputFile> urdf_file;
  if (!a.urdf_out.empty()) {
    urdf_file = std::make_unique<AtomicOutputFile>(a.urdf_out);
    urdf_file->stream() << urdf;
  }
  commit_all({&out, urdf_file.get()});
  print_summary(id, seconds);
  std::printf("identify: parameters written to %s%s%s\n", a.out.c_str(), a.urdf_out.empty() ? "" : ", URDF to ",
              a.urdf_out.c_str());
}

}  // namespace

void add_identify_command(CLI::App& app) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* cmd = app.add_subcommand("identify", "Identify a robot's inertial and friction parameters from a data set");
  cmd->add_option("--data", args->data, "CSV with q1..qN, qd1..qdN, qdd1..qddN, tau1..tauN")->required();
  add_robot_options(cmd, args->robot, "robot file (dynkern JSON or URDF): the kinematics, and the nominal parameters");
  args->robot.robot_opt->required();
  cmd->add_option("--out", args->out, "output JSON: parameters per link, base parameters with standard errors, ...")
      ->required();
  cmd->add_option("--urdf-out", args->urdf_out, "also write the robot with the identified inertials as URDF");
  add_mean_options(cmd, args->mean, "5-fold contiguous CV");
  cmd->add_option("--threads", args->threads, "threads (0 = all cores)")->capture_default_str();
  cmd->callback([args] { run_identify(*args); });
}

}  // namespace dynkern::cli
