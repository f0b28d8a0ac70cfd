// State sampling: ranges, determinism, prefix property, thread invariance,
// moments, and the trajectory mode's derivatives and frequencies.
#include <gtest/gtest.h>

#include <cmath>

#include "dynkern/core/error.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "dynkern/robot/sampling.hpp"

namespace {

using dynkern::Matrix;
using dynkern::SamplingMode;
using dynkern::StateSampling;

void expect_in_ranges(const Matrix& x, int n, const StateSampling& s, double slack = 0.0) {
  for (int block = 0; block < 3; ++block) {
    for (int i = 0; i < n; ++i) {
      const dynkern::Range& r = block == 0 ? s.q_of(i) : block == 1 ? s.qd_of(i) : s.qdd_of(i);
      const auto col = x.col(block * n + i);
      EXPECT_GE(col.minCoeff(), r.lo - slack) << "block " << block << " joint " << i;
      EXPECT_LE(col.maxCoeff(), r.hi + slack) << "block " << block << " joint " << i;
    }
  }
}

TEST(UniformSampling, DefaultRangesAndMoments) {
  const int n = 3;
  const dynkern::Index m = 60000;
  const StateSampling s;
  EXPECT_EQ(s.q.lo, -M_PI);
  EXPECT_EQ(s.q.hi, M_PI);
  EXPECT_EQ(s.qd.hi, 2.0);
  EXPECT_EQ(s.qdd.hi, 4.0);
  const Matrix x = dynkern::sample_states(n, m, 5, s);
  ASSERT_EQ(x.rows(), m);
  ASSERT_EQ(x.cols(), 3 * n);
  expect_in_ranges(x, n, s);
  const double widths[3] = {2 * M_PI, 4.0, 8.0};
  for (int c = 0; c < 3 * n; ++c) {
    const double w = widths[c / n];
    const double mean = x.col(c).mean();
    const double var = (x.col(c).array() - mean).square().mean();
    EXPECT_NEAR(mean, 0.0, 6.0 * w * std::sqrt(1.0 / 12.0 / m)) << "column " << c;
    EXPECT_NEAR(var, w * w / 12.0, 6.0 * w * w * std::sqrt(1.0 / 180.0 / m)) << "column " << c;
  }
  // Columns are uncorrelated (independent draws).
  for (int c = 1; c < 3 * n; ++c) {
    const auto a = x.col(c - 1).array() - x.col(c - 1).mean();
    const auto b = x.col(c).array() - x.col(c).mean();
    const double r = (a * b).mean() / std::sqrt(a.square().mean() * b.square().mean());
    EXPECT_LT(std::abs(r), 6.0 / std::sqrt(static_cast<double>(m)));
  }
}

TEST(UniformSampling, CustomRangesAreHonoured) {
  StateSampling s;
  s.q = {0.5, 1.0};
  s.qd = {-0.1, 0.3};
  s.qdd = {10.0, 11.0};
  const Matrix x = dynkern::sample_states(2, 5000, 1, s);
  expect_in_ranges(x, 2, s);
  EXPECT_NEAR(x.col(4).mean(), 10.5, 0.05);
}

TEST(Sampling, SamplesDependOnlyOnSeedAndIndex) {
  for (SamplingMode mode : {SamplingMode::Uniform, SamplingMode::Trajectory}) {
    StateSampling s;
    s.mode = mode;
    s.trajectory.count = 3;
    const Matrix big = dynkern::sample_states(4, 1000, 77, s);
    const Matrix small = dynkern::sample_states(4, 37, 77, s);
    EXPECT_EQ(Matrix(big.topRows(37)), small);  // prefix property
    EXPECT_EQ(dynkern::sample_states(4, 1000, 77, s), big);
    EXPECT_NE(dynkern::sample_states(4, 1000, 78, s), big);
    // One sampler, samples requested in any order.
    const dynkern::StateSampler sampler(4, 77, s);
    std::vector<double> row(12);
    for (dynkern::Index i : {999, 0, 500, 3}) {
      sampler.sample(i, row.data(), row.data() + 4, row.data() + 8);
      for (int c = 0; c < 12; ++c) EXPECT_EQ(row[static_cast<std::size_t>(c)], big(i, c));
    }
  }
}

TEST(Sampling, BitwiseIdenticalAtOneAndTwoThreads) {
  for (SamplingMode mode : {SamplingMode::Uniform, SamplingMode::Trajectory}) {
    StateSampling s;
    s.mode = mode;
    dynkern::set_num_threads(1);
    const Matrix one = dynkern::sample_states(7, 20001, 3, s);
    dynkern::set_num_threads(2);
    const Matrix two = dynkern::sample_states(7, 20001, 3, s);
    dynkern::set_num_threads(0);
    EXPECT_EQ(one, two);
  }
}

TEST(TrajectorySampling, StaysInRangesAndDerivativesAreExact) {
  StateSampling s;
  s.mode = SamplingMode::Trajectory;
  s.q = {-1.0, 2.0};
  s.trajectory.rate = 1000.0;
  s.trajectory.band = {0.2, 2.0};
  const int n = 3;
  const dynkern::Index m = 20000;  // 20 s
  const Matrix x = dynkern::sample_states(n, m, 9, s);
  expect_in_ranges(x, n, s, 1e-12);
  // Central differences over h = 1 ms: error ≤ h²/6·max|x'''| ≈ 1e-6·|q̈|·ω_max.
  const double h = 1e-3;
  for (int i = 0; i < n; ++i) {
    double err_v = 0.0, err_a = 0.0, peak_v = 0.0, peak_a = 0.0;
    for (dynkern::Index t = 1; t + 1 < m; ++t) {
      const double v = (x(t + 1, i) - x(t - 1, i)) / (2 * h);
      const double a = (x(t + 1, n + i) - x(t - 1, n + i)) / (2 * h);
      err_v = std::max(err_v, std::abs(v - x(t, n + i)));
      err_a = std::max(err_a, std::abs(a - x(t, 2 * n + i)));
      peak_v = std::max(peak_v, std::abs(x(t, n + i)));
      peak_a = std::max(peak_a, std::abs(x(t, 2 * n + i)));
    }
    EXPECT_LT(err_v, 1e-4) << "joint " << i;
    EXPECT_LT(err_a, 1e-3) << "joint " << i;
    // The amplitude scaling makes one of the three bounds tight (up to
    // phases): the trajectory uses a sizeable part of its ranges.
    const double q_span = x.col(i).maxCoeff() - x.col(i).minCoeff();
    EXPECT_GT(std::max({q_span / 3.0, peak_v / 2.0, peak_a / 4.0}), 0.2) << "joint " << i;
  }
}

TEST(TrajectorySampling, OneHarmonicHasItsFrequencyInTheBand) {
  // With one sinusoid q̈ = −ω²(q − m): ω² = −Δq̈/Δq between two samples.
  StateSampling s;
  s.mode = SamplingMode::Trajectory;
  s.trajectory.harmonics = 1;
  s.trajectory.band = {0.3, 0.4};
  s.trajectory.count = 4;
  const int n = 2;
  const Matrix x = dynkern::sample_states(n, 400, 21, s);
  for (int k = 0; k < 4; ++k) {
    for (int i = 0; i < n; ++i) {
      // Samples k and k + 4·25 belong to trajectory k, 0.25 s apart.
      const dynkern::Index a = k, b = k + 4 * 25;
      const double w2 = -(x(b, 2 * n + i) - x(a, 2 * n + i)) / (x(b, i) - x(a, i));
      const double f = std::sqrt(w2) / (2 * M_PI);
      EXPECT_GE(f, 0.3 - 1e-9);
      EXPECT_LE(f, 0.4 + 1e-9);
    }
  }
}

TEST(TrajectorySampling, InterleavesTrajectories) {
  // With K trajectories, samples s and s + K are one step of the same
  // trajectory (close together); s and s + 1 belong to different ones.
  StateSampling s;
  s.mode = SamplingMode::Trajectory;
  s.trajectory.count = 3;
  s.trajectory.rate = 1000.0;
  const Matrix x = dynkern::sample_states(2, 30, 4, s);
  for (dynkern::Index t = 0; t + 3 < 30; ++t) {
    const double step = std::abs(x(t + 3, 0) - x(t, 0));
    EXPECT_LT(step, 2.0 * 1e-3 * 1.0001);  // |q̇| ≤ 2 rad/s over 1 ms
    EXPECT_NEAR(x(t + 3, 0) - x(t, 0), 1e-3 * 0.5 * (x(t, 2) + x(t + 3, 2)), 1e-6);
  }
  EXPECT_GT(std::abs(x(1, 0) - x(0, 0)), 2e-3);
}

TEST(TrajectorySampling, ManyTrajectoriesAreDrawnPerSampleWithTheSameResult) {
  // 7 joints × 5 harmonics × 8000 trajectories exceeds what the sampler
  // keeps, so it redraws each trajectory's parameters per sample; trajectory
  // k must be the same as when fewer trajectories are kept: with K = 8000
  // sample s = k is trajectory k at t = 0 — compare with K = 8 for k < 8.
  StateSampling many;
  many.mode = SamplingMode::Trajectory;
  many.trajectory.count = 8000;
  StateSampling few = many;
  few.trajectory.count = 8;
  const Matrix a = dynkern::sample_states(7, 16000, 5, many);
  const Matrix b = dynkern::sample_states(7, 8, 5, few);
  EXPECT_EQ(Matrix(a.topRows(8)), b);
  // And sample 8000 + k is trajectory k one step later.
  const Matrix c = dynkern::sample_states(7, 16, 5, few);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(a.row(8000 + k), c.row(8 + k));
  expect_in_ranges(a, 7, many, 1e-12);
}

TEST(Sampling, RejectsInvalidOptions) {
  auto error = [](const StateSampling& s, int dof = 2, dynkern::Index n = 10) {
    try {
      dynkern::sample_states(dof, n, 1, s);
    } catch (const dynkern::InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  StateSampling s;
  EXPECT_EQ(error(s, 0), "dof: expected an integer >= 1, got 0");
  EXPECT_EQ(error(s, 2, 0), "samples: expected an integer >= 1, got 0");
  s.q = {3.0, 1.0};
  EXPECT_EQ(error(s), "q-range: expected lo < hi, got 3,1");
  s.q = {1.0, 1.0};
  EXPECT_EQ(error(s), "q-range: expected lo < hi, got 1,1");
  s = {};
  s.qdd = {-std::numeric_limits<double>::infinity(), 1.0};
  EXPECT_EQ(error(s), "qdd-range: expected finite bounds lo,hi, got -Inf,1");
  s = {};
  s.mode = SamplingMode::Trajectory;
  s.qd = {0.0, 2.0};
  EXPECT_EQ(error(s), "qd-range: expected an interval containing 0 strictly inside (trajectory mode), got 0,2");
  s = {};
  s.mode = SamplingMode::Trajectory;
  s.trajectory.band = {0.0, 1.0};
  EXPECT_EQ(error(s), "trajectory-band: expected frequencies > 0 (Hz), got 0,1");
  s.trajectory.band = {0.1, 1.0};
  s.trajectory.harmonics = 0;
  EXPECT_EQ(error(s), "trajectory-harmonics: expected an integer >= 1, got 0");
  s.trajectory.harmonics = 2;
  s.trajectory.rate = -1.0;
  EXPECT_EQ(error(s), "trajectory-rate: expected a finite value > 0 (Hz), got -1");
  s.trajectory.rate = 10.0;
  s.trajectory.count = 0;
  EXPECT_EQ(error(s), "trajectory-count: expected an integer >= 1, got 0");
  // A uniform-mode range not containing 0 is fine.
  StateSampling u;
  u.qd = {0.5, 1.0};
  EXPECT_EQ(error(u), "(no error)");
}

TEST(JointSampling, RangesFollowTheJointsLimitsAndTypes) {
  // Joint 1 revolute with limits and a velocity limit, 2 continuous, 3
  // prismatic without limits, 4 prismatic with limits.
  std::vector<dynkern::Joint> joints(4);
  joints[0].limits.lower = -1.0;
  joints[0].limits.upper = 2.0;
  joints[0].limits.velocity = 1.5;
  joints[1].type = dynkern::JointType::Continuous;
  joints[2].type = dynkern::JointType::Prismatic;
  joints[3].type = dynkern::JointType::Prismatic;
  joints[3].limits.lower = 0.0;
  joints[3].limits.upper = 0.04;
  joints[3].limits.velocity = 0.2;
  const dynkern::RobotModel robot(joints, dynkern::RobotModel::standard_gravity(), dynkern::InertialCheck::None);
  const StateSampling s = dynkern::joint_sampling(robot);
  auto expect_range = [](const dynkern::Range& r, double lo, double hi) {
    EXPECT_EQ(r.lo, lo);
    EXPECT_EQ(r.hi, hi);
  };
  expect_range(s.q_of(0), -1.0, 2.0);
  expect_range(s.qd_of(0), -1.5, 1.5);
  expect_range(s.qdd_of(0), -4.0, 4.0);
  expect_range(s.q_of(1), -M_PI, M_PI);
  expect_range(s.qd_of(1), -2.0, 2.0);
  expect_range(s.q_of(2), -0.5, 0.5);
  expect_range(s.qd_of(2), -0.5, 0.5);
  expect_range(s.qdd_of(2), -1.0, 1.0);
  expect_range(s.q_of(3), 0.0, 0.04);
  expect_range(s.qd_of(3), -0.2, 0.2);
  // Drawn states lie in them, in both modes.
  for (SamplingMode mode : {SamplingMode::Uniform, SamplingMode::Trajectory}) {
    StateSampling m = s;
    m.mode = mode;
    const Matrix x = dynkern::sample_states(4, 3000, 5, m);
    expect_in_ranges(x, 4, m, 1e-12);
    // Uniform states fill them: each joint's positions span most of their range.
    for (int i = 0; i < 4 && mode == SamplingMode::Uniform; ++i) {
      EXPECT_GT(x.col(i).maxCoeff() - x.col(i).minCoeff(), 0.95 * m.q_of(i).width()) << "joint " << i;
    }
  }
}

TEST(JointSampling, RobotWithoutLimitsDrawsTheDefaultStatesBitForBit) {
  const dynkern::RobotModel robot = dynkern::random_robot(5, 3);
  for (SamplingMode mode : {SamplingMode::Uniform, SamplingMode::Trajectory}) {
    StateSampling base;
    base.mode = mode;
    base.q = {-1.5, 1.5};
    const StateSampling joint = dynkern::joint_sampling(robot, base);
    EXPECT_EQ(joint.q_joints.size(), 5u);
    EXPECT_EQ(dynkern::sample_states(5, 500, 9, joint), dynkern::sample_states(5, 500, 9, base));
  }
}

TEST(JointSampling, RejectsBadPerJointRanges) {
  StateSampling s;
  s.q_joints = {{-1.0, 1.0}, {0.5, 0.5}};
  try {
    dynkern::sample_states(2, 10, 1, s);
    FAIL() << "no exception";
  } catch (const dynkern::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "q-range of joint 2: expected lo < hi, got 0.5,0.5");
  }
  s.q_joints = {{-1.0, 1.0}};
  EXPECT_THROW(dynkern::sample_states(2, 10, 1, s), std::invalid_argument);
  s = {};
  s.mode = SamplingMode::Trajectory;
  s.qd_joints = {{-1.0, 1.0}, {0.0, 1.0}};
  EXPECT_THROW(dynkern::sample_states(2, 10, 1, s), std::invalid_argument);
}

}  // namespace
