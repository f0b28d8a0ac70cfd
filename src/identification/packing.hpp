#pragma once
// A symmetric 4 × 4 matrix packed as 10 numbers whose Euclidean norm is the
// Frobenius norm: (J00, J11, J22, J33, √2·J01, √2·J02, √2·J12, √2·J03, √2·J13,
// √2·J23). The ADMM and barrier solvers of src/identification/ work on link
// pseudo-inertias in this form. Private.

#include <Eigen/Core>

namespace dynkern::detail {

inline constexpr double kSqrt2 = 1.4142135623730951;
inline constexpr int kPacked = 10;

inline Eigen::Matrix4d unpack(const double* v) {
  Eigen::Matrix4d j;
  const double r = 1.0 / kSqrt2;
  j << v[0], r * v[4], r * v[5], r * v[7],  //
      r * v[4], v[1], r * v[6], r * v[8],   //
      r * v[5], r * v[6], v[2], r * v[9],   //
      r * v[7], r * v[8], r * v[9], v[3];
  return j;
}

inline void pack(const Eigen::Matrix4d& j, double* v) {
  v[0] = j(0, 0);
  v[1] = j(1, 1);
  v[2] = j(2, 2);
  v[3] = j(3, 3);
  v[4] = kSqrt2 * j(0, 1);
  v[5] = kSqrt2 * j(0, 2);
  v[6] = kSqrt2 * j(1, 2);
  v[7] = kSqrt2 * j(0, 3);
  v[8] = kSqrt2 * j(1, 3);
  v[9] = kSqrt2 * j(2, 3);
}

}  // namespace dynkern::detail
