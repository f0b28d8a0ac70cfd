#include "dynkern/robot/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/robot/rnea.hpp"
#include "core/memory.hpp"
#include "robot/streams.hpp"

namespace dynkern {

void SimulationOptions::validate() const {
  if (!std::isfinite(noise) || noise < 0.0) throw_invalid("noise", "a finite standard deviation >= 0", format_value(noise));
}

namespace {

// simulate's checks of its arguments (before anything is allocated).
void check_simulation(const RobotModel& robot, Index n, const SimulationOptions& options) {
  if (robot.dof() < 1) throw_invalid("robot", "a robot with at least one link", "none");
  if (n < 1) throw_invalid("samples", "an integer >= 1", std::to_string(n));
  options.validate();
  robot.check_physical();
  if (options.normalize && robot.has_torque_scale() && robot.torque_scale_friction().has_value() &&
      *robot.torque_scale_friction() != options.friction) {
    throw_invalid("torque_scale",
                  std::string("a scale computed ") + (options.friction ? "with" : "without") +
                      " friction, like these torques",
                  std::string("one computed ") + (*robot.torque_scale_friction() ? "with" : "without") +
                      " friction (generate with matching friction, or from a robot file without torque_scale)");
  }
}

}  // namespace

SimulatedData simulate(const RobotModel& robot, Index n, std::uint64_t seed, const StateSampling& sampling,
                       const SimulationOptions& options) {
  check_simulation(robot, n, options);
  const int dof = robot.dof();
  const StateSampler sampler(dof, seed, sampling);

  SimulatedData out;
  out.data.dof = dof;
  out.data.X.resize(n, 3 * dof);
  out.clean_tau.resize(n, dof);
  out.data.tau.resize(n, dof);
  // Fresh outputs of up to hundreds of MB: fewer, larger page faults.
  for (Matrix* m : {&out.data.X, &out.clean_tau, &out.data.tau}) {
    detail::advise_huge_pages(m->data(), static_cast<std::size_t>(m->size()) * sizeof(double));
  }
  const std::size_t nd = static_cast<std::size_t>(dof);
  std::vector<double> peak(nd, 0.0);
  const double sd = options.noise;

  // One pass does all per-sample work: state, torques, friction, and the
  // noise draws (stored unscaled in data.tau until the scale is known).
#pragma omp parallel
  {
    RneaWorkspace ws(robot);
    std::vector<double> state(3 * nd), tau(nd), local_peak(nd, 0.0);
    double* q = state.data();
    double* qd = q + dof;
    double* qdd = qd + dof;
#pragma omp for schedule(static)
    for (Index s = 0; s < n; ++s) {
      sampler.sample(s, q, qd, qdd);
      rnea(robot, ws, q, qd, qdd, tau.data());
      if (options.friction) add_friction_torques(robot, qd, tau.data());
      for (int c = 0; c < 3 * dof; ++c) out.data.X(s, c) = state[static_cast<std::size_t>(c)];
      for (int i = 0; i < dof; ++i) {
        const double t = tau[static_cast<std::size_t>(i)];
        out.clean_tau(s, i) = t;
        local_peak[static_cast<std::size_t>(i)] = std::max(local_peak[static_cast<std::size_t>(i)], std::abs(t));
      }
      if (sd > 0.0) {
        Rng rng(seed, robot_streams::tag(robot_streams::kNoise, static_cast<std::uint64_t>(s)));
        for (int i = 0; i < dof; ++i) out.data.tau(s, i) = rng.normal();
      }
    }
    // A maximum is exact, so combining in any order gives the same scale.
#pragma omp critical(dynkern_simulate_peak)
    for (std::size_t i = 0; i < nd; ++i) peak[i] = std::max(peak[i], local_peak[i]);
  }

  if (options.normalize) {
    if (robot.has_torque_scale()) {
      out.torque_scale = robot.torque_scale();
      out.scale_from_robot = true;
    } else {
      out.torque_scale = peak;
      for (double& s : out.torque_scale) {
        if (!(s > 0.0)) s = 1.0;
      }
    }
  }

  // Normalise, then add the noise (SPEC §4: noise after normalising).
  for (int i = 0; i < dof; ++i) {
    const double scale = options.normalize ? out.torque_scale[static_cast<std::size_t>(i)] : 1.0;
    double* clean = out.clean_tau.col(i).data();
    double* noisy = out.data.tau.col(i).data();
#pragma omp parallel for schedule(static)
    for (Index s = 0; s < n; ++s) {
      const double c = options.normalize ? clean[s] / scale : clean[s];
      clean[s] = c;
      noisy[s] = sd > 0.0 ? c + sd * noisy[s] : c;
    }
  }
  return out;
}

}  // namespace dynkern
