#pragma once
// The pseudo-inertia J = [[½tr(I)·1 − I, h], [hᵀ, m]] of one link's 10
// standard parameters (m, h, I about the frame origin), written out from its
// definition independently of the library: the tests' reference for
// physical consistency (J ⪰ 0).
#include <Eigen/Dense>

#include "dynkern/core/types.hpp"

namespace dynkern::testing {

inline Eigen::Matrix4d pseudo_inertia(const Vector& p) {
  Eigen::Matrix3d i;
  i << p(4), p(5), p(6), p(5), p(7), p(8), p(6), p(8), p(9);
  Eigen::Matrix4d j;
  j.topLeftCorner<3, 3>() = 0.5 * i.trace() * Eigen::Matrix3d::Identity() - i;
  j.block<3, 1>(0, 3) = p.segment(1, 3);
  j.block<1, 3>(3, 0) = p.segment(1, 3).transpose();
  j(3, 3) = p(0);
  return j;
}

}  // namespace dynkern::testing
