// The robot model: poses (rpy against Eigen's rotations, the derived rpy of
// any rotation including gimbal lock), the DH conversion's frames against the
// DH transforms, and the general chain's checks.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "dynkern/core/error.hpp"
#include "dynkern/core/random.hpp"
#include "dynkern/robot/random_robot.hpp"
#include "robot/random_chain.hpp"
#include "robot/reference_dynamics.hpp"

namespace {

using dynkern::Joint;
using dynkern::Pose;
using dynkern::RobotModel;

TEST(Pose, RpyIsUrdfsFixedAxisConvention) {
  dynkern::Rng rng(1);
  for (int t = 0; t < 100; ++t) {
    const Eigen::Vector3d rpy = dynkern::test::random_vector3(rng, 4.0);
    const Pose p = Pose::from_xyz_rpy(Eigen::Vector3d(1, 2, 3), rpy);
    EXPECT_LE((p.rotation() - dynkern::test::rpy_matrix(rpy)).lpNorm<Eigen::Infinity>(), 1e-15);
    EXPECT_EQ(p.rpy(), rpy);
    EXPECT_EQ(p.translation(), Eigen::Vector3d(1, 2, 3));
  }
}

TEST(Pose, RpyOfAnyRotationReproducesIt) {
  dynkern::Rng rng(2);
  std::vector<Eigen::Matrix3d> rotations;
  for (int t = 0; t < 100; ++t) rotations.push_back(dynkern::test::rpy_matrix(dynkern::test::random_vector3(rng, 4.0)));
  // Gimbal lock: pitch ±π/2, where only roll ∓ yaw is defined.
  for (double pitch : {M_PI / 2, -M_PI / 2}) rotations.push_back(dynkern::test::rpy_matrix({0.7, pitch, -0.4}));
  for (const Eigen::Matrix3d& r : rotations) {
    const Pose p = Pose::from_rotation(r, Eigen::Vector3d::Zero());
    EXPECT_EQ(p.rotation(), r);  // stored as given
    EXPECT_LE((dynkern::rpy_rotation(p.rpy()) - r).lpNorm<Eigen::Infinity>(), 1e-14) << p.rpy().transpose();
  }
}

TEST(DhConversion, LinkFramesAreTheDhFramesTimesTheInverseOfF) {
  // Chaining the converted origins and Rot_z(q) gives L_i = DH frame i · F_i⁻¹.
  const RobotModel dh = dynkern::random_robot(6, 3);
  dynkern::Rng rng(3);
  const Eigen::VectorXd q = dynkern::test::random_vector(rng, 6, M_PI);
  Eigen::Matrix4d dh_frame = Eigen::Matrix4d::Identity(), link = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) {
    const dynkern::LinkParameters& l = dh.link(i);
    dh_frame = dh_frame * dynkern::test::dh_transform(q(i) + l.theta_offset, l.d, l.a, l.alpha);
    const Joint& j = dh.joint(i);
    Eigen::Matrix4d origin = Eigen::Matrix4d::Identity(), turn = Eigen::Matrix4d::Identity();
    origin.topLeftCorner<3, 3>() = j.origin.rotation();
    origin.topRightCorner<3, 1>() = j.origin.translation();
    turn.topLeftCorner<3, 3>() = Eigen::AngleAxisd(q(i), j.axis).toRotationMatrix();
    link = link * origin * turn;
    const Eigen::Matrix4d f = dynkern::test::dh_transform(0.0, l.d, l.a, l.alpha);
    EXPECT_LE((link * f - dh_frame).lpNorm<Eigen::Infinity>(), 1e-13) << "link " << i + 1;
    // The inertial moved by F_i: the same centre of mass in the base frame.
    const Eigen::Vector3d com_dh = dh_frame.topLeftCorner<3, 3>() * l.com + dh_frame.topRightCorner<3, 1>();
    const Eigen::Vector3d com_link = link.topLeftCorner<3, 3>() * j.inertial.com + link.topRightCorner<3, 1>();
    EXPECT_LE((com_dh - com_link).norm(), 1e-13);
  }
}

std::string chain_error(std::vector<Joint> joints, dynkern::InertialCheck check = dynkern::InertialCheck::Physical) {
  try {
    RobotModel robot(std::move(joints), RobotModel::standard_gravity(), check);
  } catch (const dynkern::InvalidArgument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(GeneralChain, ConstructorChecksEveryJoint) {
  const RobotModel valid = dynkern::test::random_chain(3, 4);
  std::vector<Joint> joints = valid.joints();
  EXPECT_EQ(chain_error(joints), "(no error)");
  EXPECT_EQ(chain_error({}), "joints: expected at least one movable joint, got none");
  auto with = [&](int i, void (*change)(Joint&)) {
    std::vector<Joint> j = joints;
    change(j[static_cast<std::size_t>(i)]);
    return j;
  };
  EXPECT_EQ(chain_error(with(1, [](Joint& j) { j.axis.setZero(); })),
            "link 2 (l2): axis: expected a non-zero vector, got (0, 0, 0)");
  EXPECT_EQ(chain_error(with(0, [](Joint& j) {
              j.origin = Pose::from_xyz_rpy(Eigen::Vector3d(0, std::nan(""), 0), Eigen::Vector3d::Zero());
            })),
            "link 1 (l1): origin xyz: expected finite coordinates, got (0, NaN, 0)");
  EXPECT_EQ(chain_error(with(2, [](Joint& j) {
              j.limits.lower = 1.0;
              j.limits.upper = 1.0;
            })),
            "link 3 (l3): limits: expected lower < upper, got 1 and 1");
  EXPECT_EQ(chain_error(with(0, [](Joint& j) { j.limits.effort = -3.0; })),
            "link 1 (l1): effort: expected a finite limit > 0, got -3");
  EXPECT_EQ(chain_error(with(0, [](Joint& j) { j.inertial.mass = 0.0; })),
            "link 1 (l1): mass: expected a finite value > 0, got 0");
  EXPECT_EQ(chain_error(with(0, [](Joint& j) { j.inertial.mass = 0.0; }), dynkern::InertialCheck::None), "(no error)");
  EXPECT_EQ(chain_error(with(1, [](Joint& j) { j.coulomb = -1.0; })),
            "link 2 (l2): coulomb: expected a finite value >= 0, got -1");
  EXPECT_EQ(chain_error(with(1, [](Joint& j) { j.offset = std::numeric_limits<double>::infinity(); }),
                        dynkern::InertialCheck::None),
            "link 2 (l2): offset: expected a finite value, got Inf");
  // A non-unit axis is normalised; a unit one is kept bit for bit.
  std::vector<Joint> scaled = with(0, [](Joint& j) { j.axis = Eigen::Vector3d(0, 3, 4); });
  const RobotModel robot(scaled, RobotModel::standard_gravity());
  EXPECT_LE((robot.joint(0).axis - Eigen::Vector3d(0, 0.6, 0.8)).norm(), 1e-16);
  EXPECT_EQ(robot.joint(1).axis, joints[1].axis);
}

}  // namespace
