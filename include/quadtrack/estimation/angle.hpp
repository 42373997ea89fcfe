// Angle helpers shared by the estimator, the TPC and the controller.
#pragma once

#include <cmath>
#include <numbers>

namespace quadtrack::estimation {

// The angle in (-pi, pi] equal to `a` modulo 2 pi.
inline double wrap_angle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double r = std::remainder(a, kTwoPi);  // in [-pi, pi]
  if (r <= -std::numbers::pi) r += kTwoPi;
  return r;
}

}  // namespace quadtrack::estimation
