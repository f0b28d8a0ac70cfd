#include "dynkern/robot/sampling.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "dynkern/core/error.hpp"
#include "robot/streams.hpp"
#include "robot/trig.hpp"

namespace dynkern {

void TrajectoryOptions::validate() const {
  if (harmonics < 1) throw_invalid("trajectory-harmonics", "an integer >= 1", std::to_string(harmonics));
  band.validate("trajectory-band");
  if (!(band.lo > 0.0)) {
    throw_invalid("trajectory-band", "frequencies > 0 (Hz)", format_value(band.lo) + "," + format_value(band.hi));
  }
  if (!std::isfinite(rate) || !(rate > 0.0)) throw_invalid("trajectory-rate", "a finite value > 0 (Hz)", format_value(rate));
  if (count < 1) throw_invalid("trajectory-count", "an integer >= 1", std::to_string(count));
}

namespace {

// One range (the shared one, or joint `joint` ≥ 1 of a per-joint list).
void validate_range(const Range& r, const char* name, int joint, bool around_zero) {
  const std::string label = joint == 0 ? std::string(name) : std::string(name) + " of joint " + std::to_string(joint);
  r.validate(label, false);
  if (around_zero && !(r.lo < 0.0 && r.hi > 0.0)) {
    throw_invalid(label, "an interval containing 0 strictly inside (trajectory mode)",
                  format_value(r.lo) + "," + format_value(r.hi));
  }
}

void validate_ranges(const Range& shared, const std::vector<Range>& joints, const char* name, bool around_zero) {
  validate_range(shared, name, 0, around_zero && joints.empty());
  for (std::size_t i = 0; i < joints.size(); ++i) validate_range(joints[i], name, static_cast<int>(i) + 1, around_zero);
}

}  // namespace

void StateSampling::validate() const {
  const bool trajectory_mode = mode == SamplingMode::Trajectory;
  validate_ranges(q, q_joints, "q-range", false);
  validate_ranges(qd, qd_joints, "qd-range", trajectory_mode);
  validate_ranges(qdd, qdd_joints, "qdd-range", trajectory_mode);
  if (trajectory_mode) trajectory.validate();
}

StateSampling prismatic_sampling() {
  StateSampling s;
  s.q = {-0.5, 0.5};
  s.qd = {-0.5, 0.5};
  s.qdd = {-1.0, 1.0};
  return s;
}

StateSampling joint_sampling(const RobotModel& robot, StateSampling base, const StateSampling& prismatic) {
  const int n = robot.dof();
  std::vector<Range> q(static_cast<std::size_t>(n)), qd(q), qdd(q);
  for (int i = 0; i < n; ++i) {
    const Joint& j = robot.joint(i);
    const StateSampling& kind = is_rotational(j.type) ? base : prismatic;
    const std::size_t k = static_cast<std::size_t>(i);
    q[k] = j.limits.has_position() ? Range{*j.limits.lower, *j.limits.upper} : kind.q_of(i);
    qd[k] = kind.qd_of(i);
    if (j.limits.velocity.has_value()) {
      qd[k].lo = std::max(qd[k].lo, -*j.limits.velocity);
      qd[k].hi = std::min(qd[k].hi, *j.limits.velocity);
    }
    qdd[k] = kind.qdd_of(i);
  }
  base.q_joints = std::move(q);
  base.qd_joints = std::move(qd);
  base.qdd_joints = std::move(qdd);
  return base;
}

StateSampler::StateSampler(int dof, std::uint64_t seed, const StateSampling& sampling)
    : dof_(dof), seed_(seed), sampling_(sampling) {
  if (dof < 1) throw_invalid("dof", "an integer >= 1", std::to_string(dof));
  for (const auto& [ranges, name] : {std::pair{&sampling_.q_joints, "q-range"}, std::pair{&sampling_.qd_joints, "qd-range"},
                                     std::pair{&sampling_.qdd_joints, "qdd-range"}}) {
    if (!ranges->empty() && static_cast<int>(ranges->size()) != dof) {
      throw_invalid(name, std::to_string(dof) + " per-joint ranges (or none)", std::to_string(ranges->size()));
    }
  }
  sampling_.validate();
  if (sampling_.mode != SamplingMode::Trajectory) return;
  // Precompute the parameters of a moderate number of trajectories; beyond
  // that (e.g. one trajectory per sample) each sample redraws its own from the
  // same stream, so the states are the same either way.
  const std::size_t per_trajectory = static_cast<std::size_t>(dof) * static_cast<std::size_t>(sampling_.trajectory.harmonics);
  if (static_cast<std::size_t>(sampling_.trajectory.count) * per_trajectory > kPrecomputeLimit) return;
  const std::size_t n = static_cast<std::size_t>(dof);
  centre_.resize(static_cast<std::size_t>(sampling_.trajectory.count) * n);
  terms_.resize(static_cast<std::size_t>(sampling_.trajectory.count) * per_trajectory);
  for (int k = 0; k < sampling_.trajectory.count; ++k) {
    draw_trajectory(k, terms_.data() + static_cast<std::size_t>(k) * per_trajectory, centre_.data() + static_cast<std::size_t>(k) * n);
  }
}

void StateSampler::draw_trajectory(int k, Sinusoid* terms, double* centres) const {
  const TrajectoryOptions& t = sampling_.trajectory;
  const int h_count = t.harmonics;
  const double two_pi = 2.0 * std::numbers::pi;
  Rng rng(seed_, robot_streams::tag(robot_streams::kTrajectory, static_cast<std::uint64_t>(k)));
  for (int i = 0; i < dof_; ++i) {
    const Range& q_range = sampling_.q_of(i);
    const double half_width = 0.5 * q_range.width();
    const double qd_max = std::min(-sampling_.qd_of(i).lo, sampling_.qd_of(i).hi);
    const double qdd_max = std::min(-sampling_.qdd_of(i).lo, sampling_.qdd_of(i).hi);
    Sinusoid* joint = terms + static_cast<std::size_t>(i) * static_cast<std::size_t>(h_count);
    double sum_a = 0.0, sum_v = 0.0, sum_acc = 0.0;
    for (int h = 0; h < h_count; ++h) {
      const double f = t.band.draw(rng);
      const double phase = Range{0.0, two_pi}.draw(rng);
      const double raw = Range{0.5, 1.0}.draw(rng);
      const double omega = two_pi * f;
      joint[h] = {raw, omega, phase};
      sum_a += raw;
      sum_v += raw * omega;
      sum_acc += raw * omega * omega;
    }
    const double scale = std::min({half_width / sum_a, qd_max / sum_v, qdd_max / sum_acc});
    double reach = 0.0;
    for (int h = 0; h < h_count; ++h) {
      joint[h].amplitude *= scale;
      reach += joint[h].amplitude;
    }
    reach = std::min(reach, half_width);
    centres[i] = Range{q_range.lo + reach, q_range.hi - reach}.draw(rng);
  }
}

void StateSampler::sample(Index s, double* q, double* qd, double* qdd) const {
  const int n = dof_;
  if (sampling_.mode == SamplingMode::Uniform) {
    Rng rng(seed_, robot_streams::tag(robot_streams::kState, static_cast<std::uint64_t>(s)));
    for (int i = 0; i < n; ++i) q[i] = sampling_.q_of(i).draw(rng);
    for (int i = 0; i < n; ++i) qd[i] = sampling_.qd_of(i).draw(rng);
    for (int i = 0; i < n; ++i) qdd[i] = sampling_.qdd_of(i).draw(rng);
    return;
  }
  const TrajectoryOptions& t = sampling_.trajectory;
  const Index k = s % t.count;
  const double time = static_cast<double>(s / t.count) / t.rate;
  const int h_count = t.harmonics;
  const std::size_t per_trajectory = static_cast<std::size_t>(n) * static_cast<std::size_t>(h_count);
  const Sinusoid* terms = nullptr;
  const double* centres = nullptr;
  std::vector<Sinusoid> own_terms;
  std::vector<double> own_centres;
  if (!terms_.empty()) {
    terms = terms_.data() + static_cast<std::size_t>(k) * per_trajectory;
    centres = centre_.data() + static_cast<std::size_t>(k) * static_cast<std::size_t>(n);
  } else {
    own_terms.resize(per_trajectory);
    own_centres.resize(static_cast<std::size_t>(n));
    draw_trajectory(static_cast<int>(k), own_terms.data(), own_centres.data());
    terms = own_terms.data();
    centres = own_centres.data();
  }
  for (int i = 0; i < n; ++i) {
    const Sinusoid* joint = terms + static_cast<std::size_t>(i) * static_cast<std::size_t>(h_count);
    double p = centres[i], v = 0.0, a = 0.0;
    for (int h = 0; h < h_count; ++h) {
      const double arg = joint[h].omega * time + joint[h].phase;
      double sn = 0.0, cs = 0.0;
      detail::sincos(arg, sn, cs);
      const double aw = joint[h].amplitude * joint[h].omega;
      p += joint[h].amplitude * sn;
      v += aw * cs;
      a -= aw * joint[h].omega * sn;
    }
    q[i] = p;
    qd[i] = v;
    qdd[i] = a;
  }
}

Matrix sample_states(int dof, Index n, std::uint64_t seed, const StateSampling& sampling) {
  if (n < 1) throw_invalid("samples", "an integer >= 1", std::to_string(n));
  const StateSampler sampler(dof, seed, sampling);
  Matrix x(n, 3 * dof);
#pragma omp parallel
  {
    std::vector<double> row(static_cast<std::size_t>(3 * dof));
#pragma omp for schedule(static)
    for (Index s = 0; s < n; ++s) {
      sampler.sample(s, row.data(), row.data() + dof, row.data() + 2 * dof);
      for (int c = 0; c < 3 * dof; ++c) x(s, c) = row[static_cast<std::size_t>(c)];
    }
  }
  return x;
}

}  // namespace dynkern
