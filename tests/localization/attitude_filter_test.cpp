#include "robot/localization/attitude_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "robot/geometry/angles.hpp"
#include "robot/localization/measurements.hpp"

namespace we::localization {
namespace {

// The angle between the filter's up and the true up of a level body [rad].
double tilt(const AttitudeFilter& f) {
  const geometry::Vec3 up = f.orientation().conjugate() * geometry::Vec3::UnitZ();
  return std::acos(std::clamp(up.z(), -1.0, 1.0));
}

// A level body turning left at 1 rad/s and 0.5 m/s for 30 s at 250 Hz: the
// accelerometer feels 0.5 m/s^2 to the left besides gravity. Told the
// body's acceleration (w x v), the filter stays level; not told, it leans
// as a device AHRS does.
TEST(AttitudeFilter, TheBodysOwnAccelerationTakenOutKeepsItLevelInATurn) {
  const geometry::Vec3 w(0.0, 0.0, 1.0), v(0.5, 0.0, 0.0);
  const geometry::Vec3 f = w.cross(v) + geometry::Vec3(0.0, 0.0, kStandardGravity);
  auto run = [&](bool compensated) {
    AttitudeFilter filter;
    for (int k = 0; k < 250 * 30; ++k)
      filter.update(w, f, compensated ? w.cross(v) : geometry::Vec3::Zero(), 0.004);
    return tilt(filter);
  };
  EXPECT_LT(run(true), geometry::deg_to_rad(0.01));
  EXPECT_GT(run(false), geometry::deg_to_rad(0.5));
}

// At rest with a 0.2 deg/s gyro bias on x: the integral term learns it and
// the attitude does not drift away with it.
TEST(AttitudeFilter, LearnsTheGyroBiasAndHoldsTheAttitude) {
  AttitudeFilter filter;
  const geometry::Vec3 bias(geometry::deg_to_rad(0.2), 0.0, 0.0);
  const geometry::Vec3 g(0.0, 0.0, kStandardGravity);
  for (int k = 0; k < 250 * 600; ++k) filter.update(bias, g, geometry::Vec3::Zero(), 0.004);
  EXPECT_NEAR(filter.gyro_bias().x(), bias.x(), geometry::deg_to_rad(0.01));
  EXPECT_LT(tilt(filter), geometry::deg_to_rad(0.02));
}

// The first sample sets roll and pitch from gravity; a shock (the
// compensated force far from g) does not pull the attitude.
TEST(AttitudeFilter, StartsFromGravityAndIgnoresAShock) {
  AttitudeFilter filter;
  const double pitch = geometry::deg_to_rad(5.0);
  const geometry::Vec3 g(-kStandardGravity * std::sin(pitch), 0.0,
                         kStandardGravity * std::cos(pitch));
  filter.update(geometry::Vec3::Zero(), g, geometry::Vec3::Zero(), 0.0);
  ASSERT_TRUE(filter.initialised());
  EXPECT_NEAR(geometry::rpy_from_rotation(filter.orientation().toRotationMatrix()).pitch, pitch,
              1e-9);
  const auto before = filter.orientation();
  filter.update(geometry::Vec3::Zero(), 3.0 * g + geometry::Vec3(20.0, 0.0, 0.0),
                geometry::Vec3::Zero(), 0.004);
  EXPECT_LT(before.angularDistance(filter.orientation()), 1e-12);
}

TEST(AttitudeFilter, BadParamsAreRefusedByName) {
  AttitudeFilterParams p;
  p.kp = 0.0;
  try {
    AttitudeFilter f(p);
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("kp"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace we::localization
