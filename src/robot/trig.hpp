#pragma once
// sin and cos for the simulator, written out so that torques neither depend on
// the platform's libm nor pay for its scalar calls (docs/robot.md,
// "Determinism"; docs/performance.md). Include only from sources compiled with
// -ffp-contract=off (src/robot/), so that every platform rounds alike.
//
// Method (fdlibm's, Sun Microsystems 1993): Cody–Waite reduction
// x = k·π/2 + r with π/2 split in 33 + 33 + 53 bits (k·p1 and k·p2 exact for
// |k| < 2^20), then the minimax polynomials of fdlibm's __kernel_sin and
// __kernel_cos on |r| ≤ π/4, and the quadrant k mod 4 picks and signs them.
// Accuracy: within 2 ulp of the correctly rounded result for |x| ≤ 1e5 (tested
// against std::sin/std::cos); larger or non-finite arguments use std::sin/cos.
#include <cmath>
#include <cstdint>

namespace dynkern::detail {

inline constexpr double kTrigFastLimit = 1e5;

// One argument with |x| ≤ kTrigFastLimit. Branch-free so that loops over
// fixed blocks vectorise.
inline void sincos_reduced(double x, double& s, double& c) {
  constexpr double kTwoOverPi = 0.6366197723675814;
  constexpr double kShift = 0x1.8p52;               // x + 1.5·2^52 − 1.5·2^52 rounds x to an integer
  constexpr double kPio2_1 = 1.5707963267341256;    // 0x3FF921FB54400000, first 33 bits of π/2
  constexpr double kPio2_2 = 6.077100506303966e-11; // 0x3DD0B4611A600000, next 33 bits
  constexpr double kPio2_3 = 2.0222662487959506e-21;// 0x3BA3198A2E037073, the rest (53 bits)
  constexpr double kS1 = -1.66666666666666324348e-01, kS2 = 8.33333333332248946124e-03,
                   kS3 = -1.98412698298579493134e-04, kS4 = 2.75573137070700676789e-06,
                   kS5 = -2.50507602534068634195e-08, kS6 = 1.58969099521155010221e-10;
  constexpr double kC1 = 4.16666666666666019037e-02, kC2 = -1.38888888888741095749e-03,
                   kC3 = 2.48015872894767294178e-05, kC4 = -2.75573143513906633035e-07,
                   kC5 = 2.08757232129817482790e-09, kC6 = -1.13596475577881948265e-11;
  const double kd = (x * kTwoOverPi + kShift) - kShift;
  const double r = ((x - kd * kPio2_1) - kd * kPio2_2) - kd * kPio2_3;
  const double z = r * r;
  const double poly = r + (r * z) * (kS1 + z * (kS2 + z * (kS3 + z * (kS4 + z * (kS5 + z * kS6)))));
  const double sr = z == 0.0 ? r : poly;  // keeps sin(−0) = −0
  const double hz = 0.5 * z;
  const double w = 1.0 - hz;
  const double cr = w + (((1.0 - w) - hz) + (z * z) * (kC1 + z * (kC2 + z * (kC3 + z * (kC4 + z * (kC5 + z * kC6))))));
  const auto k = static_cast<std::int64_t>(kd);
  const bool swap = (k & 1) != 0;
  const double ss = swap ? cr : sr;
  const double cc = swap ? sr : cr;
  s = (k & 2) != 0 ? -ss : ss;
  c = ((k + 1) & 2) != 0 ? -cc : cc;
}

// sin x and cos x for any double.
inline void sincos(double x, double& s, double& c) {
  if (std::abs(x) <= kTrigFastLimit) {
    sincos_reduced(x, s, c);
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}

inline constexpr int kTrigBlock = 8;

// s[i], c[i] = sin x[i], cos x[i] for i < n, with n a multiple of kTrigBlock
// (pad the arrays): each block of 8 runs in vector registers when all its
// arguments are in range, through the scalar `sincos` otherwise.
inline void sincos_array(const double* x, int n, double* s, double* c) {
  for (int b = 0; b < n; b += kTrigBlock) {
    bool in_range = true;
    for (int j = 0; j < kTrigBlock; ++j) in_range = in_range && std::abs(x[b + j]) <= kTrigFastLimit;
    if (in_range) {
      for (int j = 0; j < kTrigBlock; ++j) sincos_reduced(x[b + j], s[b + j], c[b + j]);
    } else {
      for (int j = 0; j < kTrigBlock; ++j) sincos(x[b + j], s[b + j], c[b + j]);
    }
  }
}

}  // namespace dynkern::detail
