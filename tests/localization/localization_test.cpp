// The velocity and position UKFs and the localization pipeline.
#include <gtest/gtest.h>

#include <cmath>

#include "robot/geometry/angles.hpp"
#include "robot/localization/odometry_3d.hpp"
#include "robot/localization/position_ukf.hpp"
#include "robot/localization/velocity_ukf.hpp"

namespace we::localization {
namespace {

using std::chrono::milliseconds;
using time::Time;

hal::ImuSample imu_at(Time t, double wz, double ay) {
  hal::ImuSample s;
  s.stamp = t;
  s.angular_velocity = geometry::Vec3(0, 0, wz);
  s.specific_force = geometry::Vec3(0, ay, 9.80665);
  return s;
}

TEST(VelocityUkf, TrustsTheGyroOverOdometryThatSlipsInATurn) {
  VelocityUkf f({});
  // True turn: 0.5 m/s at 0.95 rad/s; the encoders say 1.24 rad/s (ICR shift).
  for (int i = 0; i < 250 * 10; ++i) {
    const Time t = milliseconds(4 * i);
    if (i % 5 == 0) f.add_odometry({t, 0.5, 1.24});
    f.add_imu(imu_at(t, 0.95, 0.5 * 0.95));
  }
  const auto tw = f.twist(milliseconds(4 * 2499));
  EXPECT_TRUE(tw.valid);
  EXPECT_NEAR(tw.w.z(), 0.95, 0.005);
  EXPECT_NEAR(tw.v.x(), 0.5, 0.02);
}

}  // namespace
}  // namespace we::localization
