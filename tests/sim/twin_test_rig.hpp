#pragma once

#include <chrono>

#include "robot/sim/twin.hpp"

namespace we::sim::test {

/// A site with only a datum (no rings, no zones).
inline site::Site bare_site() {
  site::Site s;
  s.name = "t";
  s.datum = {56.2295, 9.5810, 62.0};
  return s;
}

/// Steps the twin at 250 Hz for `seconds` with constant motor set-points.
inline void drive(Twin& twin, time::Time& now, double seconds, double left_rpm,
                  double right_rpm) {
  const int n = static_cast<int>(seconds * 250.0);
  for (int i = 0; i < n; ++i) {
    twin.drive().command_motor_rpm(left_rpm, right_rpm);
    twin.step(now);
    now += std::chrono::milliseconds(4);
  }
}

}  // namespace we::sim::test
