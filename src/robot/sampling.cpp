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

void StateSampling::validate() const {
  q.validate("q-range", false);
  qd.validate("qd-range", false);
  qdd.validate("qdd-range", false);
  if (mode == SamplingMode::Trajectory) {
    if (!(qd.lo < 0.0 && qd.hi > 0.0)) {
      throw_invalid("qd-range", "an interval containing 0 strictly inside (trajectory mode)",
                    format_value(qd.lo) + "," + format_value(qd.hi));
    }
    if (!(qdd.lo < 0.0 && qdd.hi > 0.0)) {
      throw_invalid("qdd-range", "an interval containing 0 strictly inside (trajectory mode)",
                    format_value(qdd.lo) + "," + format_value(qdd.hi));
    }
    trajectory.validate();
  }
}

StateSampler::StateSampler(int dof, std::uint64_t seed, const StateSampling& sampling)
    : dof_(dof), seed_(seed), sampling_(sampling) {
  if (dof < 1) throw_invalid("dof", "an integer >= 1", std::to_string(dof));
  sampling_.validate();
  if (sampling_.mode != SamplingMode::Trajectory) return;
  const TrajectoryOptions& t = sampling_.trajectory;
  const int h_count = t.harmonics;
  const double half_width = 0.5 * sampling_.q.width();
  const double qd_max = std::min(-sampling_.qd.lo, sampling_.qd.hi);
  const double qdd_max = std::min(-sampling_.qdd.lo, sampling_.qdd.hi);
  const double two_pi = 2.0 * std::numbers::pi;
  centre_.resize(static_cast<std::size_t>(t.count) * static_cast<std::size_t>(dof));
  terms_.resize(centre_.size() * static_cast<std::size_t>(h_count));
  for (int k = 0; k < t.count; ++k) {
    Rng rng(seed, robot_streams::tag(robot_streams::kTrajectory, static_cast<std::uint64_t>(k)));
    for (int i = 0; i < dof; ++i) {
      const std::size_t joint = static_cast<std::size_t>(k) * static_cast<std::size_t>(dof) + static_cast<std::size_t>(i);
      Sinusoid* terms = terms_.data() + joint * static_cast<std::size_t>(h_count);
      double sum_a = 0.0, sum_v = 0.0, sum_acc = 0.0;
      for (int h = 0; h < h_count; ++h) {
        const double f = t.band.draw(rng);
        const double phase = Range{0.0, two_pi}.draw(rng);
        const double raw = Range{0.5, 1.0}.draw(rng);
        const double omega = two_pi * f;
        terms[h] = {raw, omega, phase};
        sum_a += raw;
        sum_v += raw * omega;
        sum_acc += raw * omega * omega;
      }
      const double scale = std::min({half_width / sum_a, qd_max / sum_v, qdd_max / sum_acc});
      double reach = 0.0;
      for (int h = 0; h < h_count; ++h) {
        terms[h].amplitude *= scale;
        reach += terms[h].amplitude;
      }
      reach = std::min(reach, half_width);
      centre_[joint] = Range{sampling_.q.lo + reach, sampling_.q.hi - reach}.draw(rng);
    }
  }
}

void StateSampler::sample(Index s, double* q, double* qd, double* qdd) const {
  const int n = dof_;
  if (sampling_.mode == SamplingMode::Uniform) {
    Rng rng(seed_, robot_streams::tag(robot_streams::kState, static_cast<std::uint64_t>(s)));
    for (int i = 0; i < n; ++i) q[i] = sampling_.q.draw(rng);
    for (int i = 0; i < n; ++i) qd[i] = sampling_.qd.draw(rng);
    for (int i = 0; i < n; ++i) qdd[i] = sampling_.qdd.draw(rng);
    return;
  }
  const TrajectoryOptions& t = sampling_.trajectory;
  const Index k = s % t.count;
  const double time = static_cast<double>(s / t.count) / t.rate;
  const int h_count = t.harmonics;
  for (int i = 0; i < n; ++i) {
    const std::size_t joint = static_cast<std::size_t>(k) * static_cast<std::size_t>(n) + static_cast<std::size_t>(i);
    const Sinusoid* terms = terms_.data() + joint * static_cast<std::size_t>(h_count);
    double p = centre_[joint], v = 0.0, a = 0.0;
    for (int h = 0; h < h_count; ++h) {
      const double arg = terms[h].omega * time + terms[h].phase;
      double sn = 0.0, cs = 0.0;
      detail::sincos(arg, sn, cs);
      const double aw = terms[h].amplitude * terms[h].omega;
      p += terms[h].amplitude * sn;
      v += aw * cs;
      a -= aw * terms[h].omega * sn;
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
