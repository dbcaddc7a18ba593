// The localization pipeline: sensor samples in, twist and pose out.
#include "robot/runtime/localization_pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace we::runtime {
namespace {

using std::chrono::milliseconds;

// 4 s at 0.5 m/s on flat ground; with `shock`, one accelerometer sample at
// +8 g along x at 3 s. Returns the velocity UKF's and the position UKF's
// forward speed at the end, and how many samples the pipeline saw clipped.
struct ShockRun {
  double velocity_ukf_vx, position_ukf_vx;
  std::size_t clipped;
};
ShockRun drive_through_a_shock(bool shock, double accel_range_mps2) {
  const kinematics::TrackedKinematics kinematics({});
  LocalizationParams params;
  params.accel_range_mps2 = accel_range_mps2;
  LocalizationPipeline loc(params, kinematics, {}, geometry::Isometry3::Identity());
  const auto rpm = kinematics.inverse({0.5, 0.0});
  for (int i = 0; i <= 250 * 4; ++i) {
    const time::Time t = milliseconds(4 * i);
    if (i % 5 == 0) loc.on_encoders({t, rpm.left, rpm.right, 0, 0});
    hal::ImuSample s;
    s.stamp = t;
    s.specific_force = geometry::Vec3(0.0, 0.0, localization::kStandardGravity);
    if (shock && i == 250 * 3) s.specific_force.x() = 8.0 * localization::kStandardGravity;
    loc.on_imu({s});
  }
  const time::Time end = milliseconds(4 * 250 * 4);
  return {loc.velocity_twist(end).v.x(), loc.estimate(end).v_base.x(),
          loc.clipped_accelerometer_samples()};
}

// A sample at the accelerometer's full scale (a shock that clipped it) is
// not a measurement: neither UKF integrates it, the gyro is still used.
TEST(LocalizationPipeline, AClippedAccelerometerSampleIsNotIntegrated) {
  const double range = LocalizationParams{}.accel_range_mps2;
  const auto calm = drive_through_a_shock(false, range);
  const auto clipped = drive_through_a_shock(true, range);
  EXPECT_EQ(calm.clipped, 0u);
  EXPECT_EQ(clipped.clipped, 1u);
  EXPECT_NEAR(clipped.velocity_ukf_vx, calm.velocity_ukf_vx, 0.002);
  EXPECT_NEAR(clipped.position_ukf_vx, calm.position_ukf_vx, 0.002);
  // Integrated as if it were motion, the same sample throws the estimate off.
  const auto integrated = drive_through_a_shock(true, 1e6);
  EXPECT_EQ(integrated.clipped, 0u);
  EXPECT_GT(std::abs(integrated.position_ukf_vx - calm.position_ukf_vx), 0.02);
}

}  // namespace
}  // namespace we::runtime
