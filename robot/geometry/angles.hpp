#pragma once

#include <cmath>
#include <numbers>

namespace we::geometry {

inline constexpr double kPi = std::numbers::pi;

/// Wraps an angle [rad] into (-pi, pi].
inline double wrap_angle(double a) {
  if (a > -kPi && a <= kPi) return a;  // the usual case, and the same as below
  a = std::remainder(a, 2.0 * kPi);    // [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

/// Shortest signed difference a - b [rad], in (-pi, pi].
inline double angle_diff(double a, double b) { return wrap_angle(a - b); }

inline constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
inline constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace we::geometry
