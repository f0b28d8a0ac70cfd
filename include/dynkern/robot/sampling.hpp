#pragma once
/// \file
/// Joint states (q, q̇, q̈) for simulated data sets (SPEC §4, docs/robot.md):
/// i.i.d. uniform draws, or smooth trajectories made of sums of sinusoids
/// whose q̇ and q̈ are their exact derivatives.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "dynkern/core/types.hpp"
#include "dynkern/robot/range.hpp"
#include "dynkern/robot/robot.hpp"

namespace dynkern {

/// How states are drawn.
enum class SamplingMode {
  Uniform,     ///< every q_i, q̇_i, q̈_i independent and uniform in its range
  Trajectory,  ///< q_i(t) a sum of sinusoids sampled at a fixed rate
};

/// Parameters of the trajectory mode. Joint i of trajectory k follows
///
///     q_i(t) = m_i + Σ_{h=1..H} A_ih · sin(2π f_ih t + φ_ih),
///
/// with q̇ and q̈ its exact derivatives, f_ih uniform in the band, φ_ih uniform
/// in [0, 2π), raw amplitudes r_ih uniform in [0.5, 1) scaled by one factor
/// per joint, the largest for which the bounds Σ A, Σ A·2πf and Σ A·(2πf)²
/// fit inside the q half-width and the q̇ and q̈ ranges; m_i is uniform among
/// the centres that keep q_i inside its range. So every sampled state lies
/// in the ranges (up to rounding).
struct TrajectoryOptions {
  int harmonics = 5;           ///< H, sinusoids per joint (≥ 1)
  Range band{0.1, 1.0};        ///< frequency band [f_min, f_max] (Hz), 0 < f_min ≤ f_max
  double rate = 100.0;         ///< sampling rate (samples per second per trajectory, > 0)
  int count = 1;               ///< independent trajectories K (≥ 1), interleaved: sample s
                               ///< is trajectory s mod K at time ⌊s/K⌋ / rate

  /// Throws `InvalidArgument` naming the option when a condition above fails.
  void validate() const;
};

/// The distribution of the states. Ranges are in the joints' units: rad,
/// rad/s, rad/s² for rotational joints, m, m/s, m/s² for prismatic ones.
struct StateSampling {
  SamplingMode mode = SamplingMode::Uniform;       ///< uniform (default) or trajectories
  Range q{-3.141592653589793, 3.141592653589793};  ///< joint positions (rad), default [−π, π]
  Range qd{-2.0, 2.0};                              ///< joint velocities (rad/s), default ±2
  Range qdd{-4.0, 4.0};                             ///< joint accelerations (rad/s²), default ±4
  /// Per-joint position ranges (N entries) replacing `q` joint by joint;
  /// empty: `q` for every joint. Likewise `qd_joints` and `qdd_joints`.
  std::vector<Range> q_joints;
  std::vector<Range> qd_joints;   ///< per-joint velocity ranges, or empty
  std::vector<Range> qdd_joints;  ///< per-joint acceleration ranges, or empty
  TrajectoryOptions trajectory;   ///< used in `SamplingMode::Trajectory`

  /// The position, velocity and acceleration range of joint i (0-based).
  const Range& q_of(int i) const { return q_joints.empty() ? q : q_joints[static_cast<std::size_t>(i)]; }
  const Range& qd_of(int i) const { return qd_joints.empty() ? qd : qd_joints[static_cast<std::size_t>(i)]; }
  const Range& qdd_of(int i) const { return qdd_joints.empty() ? qdd : qdd_joints[static_cast<std::size_t>(i)]; }

  /// Throws `InvalidArgument` ("q-range: expected lo < hi, got 3,1";
  /// "q-range of joint 2: …") unless every range is finite with lo < hi; in
  /// trajectory mode the q̇ and q̈ ranges must also contain 0 strictly
  /// inside (sinusoids are zero-mean) and the trajectory options must be
  /// valid.
  void validate() const;
};

/// Ranges for prismatic joints without limits: q ∈ [−0.5, 0.5] m, q̇ ∈
/// [−0.5, 0.5] m/s, q̈ ∈ [−1, 1] m/s² (only q, qd and qdd are set).
StateSampling prismatic_sampling();

/// Default state ranges of a robot's joints, from its URDF-style limits where
/// it has them (docs/robot.md, "States"):
/// - position: [lower, upper] when both limits are given, otherwise
///   `rotational.q` for a rotational joint and `prismatic.q` for a prismatic one;
/// - velocity: `rotational.qd` or `prismatic.qd`, narrowed to ±velocity limit
///   where one is given;
/// - acceleration: `rotational.qdd` or `prismatic.qdd`.
/// Returns `base` with `q_joints`, `qd_joints` and `qdd_joints` filled (N
/// entries each). A robot without limits or prismatic joints gets the
/// rotational ranges for every joint: the same states as `base` itself.
StateSampling joint_sampling(const RobotModel& robot, StateSampling base = {},
                             const StateSampling& prismatic = prismatic_sampling());

/// Draws states: sample s depends only on (seed, s, dof, sampling) — not on
/// the number of samples, the thread count or the order of the calls — so a
/// set of m samples is the first m rows of any larger set of the same seed.
/// Uniform mode: sample s draws q_1..q_N, q̇_1..q̇_N, q̈_1..q̈_N in that order
/// from `Rng` stream s of the seed. Trajectory mode: trajectory k's
/// parameters come from its own stream (kept for up to 2^18 sinusoids in
/// all, redrawn per sample beyond that). Thread-safe (const).
class StateSampler {
 public:
  /// Validates `sampling` (see `StateSampling::validate`) and `dof` ≥ 1, and
  /// draws the trajectory parameters. O(N·H·K).
  StateSampler(int dof, std::uint64_t seed, const StateSampling& sampling);

  /// N, the number of joints of each state.
  int dof() const { return dof_; }
  /// Writes sample s: N values each to q (rad), qd (rad/s), qdd (rad/s²).
  /// O(N) uniform, O(N·H) trajectory.
  void sample(Index s, double* q, double* qd, double* qdd) const;

 private:
  struct Sinusoid {
    double amplitude, omega, phase;  // A, 2πf (rad/s), φ
  };
  // Trajectories whose parameters are kept (count·N·H sinusoids at most).
  static constexpr std::size_t kPrecomputeLimit = std::size_t{1} << 18;
  // Trajectory k's N·H sinusoids and N centres, from its own stream.
  void draw_trajectory(int k, Sinusoid* terms, double* centres) const;

  int dof_;
  std::uint64_t seed_;
  StateSampling sampling_;
  std::vector<double> centre_;    // [k·N + i], empty when drawn per sample
  std::vector<Sinusoid> terms_;   // [(k·N + i)·H + h]
};

/// n states as an n × 3N matrix with columns q1..qN, qd1..qdN, qdd1..qddN
/// (the layout of `Dataset::X`), in parallel over samples. Throws
/// `InvalidArgument` for dof < 1, n < 1 or invalid sampling options.
Matrix sample_states(int dof, Index n, std::uint64_t seed, const StateSampling& sampling = {});

}  // namespace dynkern
