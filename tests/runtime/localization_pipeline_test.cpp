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
  double velocity_ukf_vx, position_ukf_vx, position_ukf_vz;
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
    // A kick forward and up: the velocity UKF takes the accelerometer's
    // three axes, the position UKF its z (the heave).
    if (shock && i == 250 * 3)
      s.specific_force = geometry::Vec3(8.0, 0.0, 9.0) * localization::kStandardGravity;
    loc.on_imu({s});
  }
  const time::Time end = milliseconds(4 * 250 * 4);
  const auto e = loc.estimate(end);
  return {loc.velocity_twist(end).v.x(), e.v_base.x(), e.v_base.z(),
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
  EXPECT_NEAR(clipped.position_ukf_vz, calm.position_ukf_vz, 0.002);
  // Integrated as if it were motion, the same sample throws the position
  // UKF's heave off (the velocity UKF's odometry pulls its vx back within
  // the second before the end).
  const auto integrated = drive_through_a_shock(true, 1e6);
  EXPECT_EQ(integrated.clipped, 0u);
  EXPECT_GT(std::abs(integrated.position_ukf_vz - calm.position_ukf_vz), 0.02);
}

// 10 s standing (encoder counts unchanged), then 4 s straight ahead: 1 s
// accelerating at 0.4 m/s^2 (the accelerometer sees it), 3 s at 0.4 m/s.
// Counts the position UKF's measurements in the standing part (after its
// first 2 s) and in 20 ms from the 5th sample of motion.
struct StandThenDrive {
  std::size_t standing_updates, start_updates;
  bool stationary_while_standing, stationary_while_driving;
  geometry::Vec3 p_end;
};
StandThenDrive stand_then_drive(const LocalizationParams& params) {
  const kinematics::TrackedKinematics kinematics({});
  LocalizationPipeline loc(params, kinematics, {}, geometry::Isometry3::Identity());
  constexpr double kAccel = 0.4, kCountsPerMetre = 1000.0;
  StandThenDrive out{};
  std::size_t at_2s = 0, at_first_report = 0;
  for (int i = 0; i <= 250 * 14; ++i) {
    const time::Time t = milliseconds(4 * i);
    const double tm = std::max(0.0, 0.004 * i - 10.0);  // time moving [s]
    const double v = kAccel * std::min(tm, 1.0);
    const double x = tm < 1.0 ? 0.5 * kAccel * tm * tm : 0.2 + 0.4 * (tm - 1.0);
    if (i % 5 == 0) {
      const auto rpm = kinematics.inverse({v, 0.0});
      const auto count = static_cast<std::int64_t>(x * kCountsPerMetre);
      loc.on_encoders({t, rpm.left, rpm.right, count, count});
      if (i == 250 * 10 + 5) at_first_report = loc.position_updates();
    }
    hal::ImuSample s;
    s.stamp = t;
    s.specific_force =
        geometry::Vec3(tm > 0.0 && tm <= 1.0 ? kAccel : 0.0, 0.0, localization::kStandardGravity);
    loc.on_imu({s});
    if (i == 250 * 2) at_2s = loc.position_updates();
    if (i == 250 * 9) out.stationary_while_standing = loc.stationary();
    if (i == 250 * 10) out.standing_updates = loc.position_updates() - at_2s;
    if (i == 250 * 10 + 10) out.start_updates = loc.position_updates() - at_first_report;
    if (i == 250 * 12) out.stationary_while_driving = loc.stationary();
  }
  out.p_end = loc.estimate(milliseconds(4 * 250 * 14)).T_map_base.translation();
  return out;
}

// Standing for a closure, the 250 Hz twists would only repeat a zero: they
// go in at the stationary rate, and at the full rate again from the first
// moving encoder report, so the drive that follows ends where it would have.
TEST(LocalizationPipeline, StandingStillFeedsThePositionUkfAtTheStationaryRate) {
  LocalizationParams params;
  const auto decimated = stand_then_drive(params);
  EXPECT_TRUE(decimated.stationary_while_standing);
  EXPECT_FALSE(decimated.stationary_while_driving);
  // 8 s at 10 Hz, a twist and an attitude each time (at 250 Hz: 4000).
  EXPECT_NEAR(static_cast<double>(decimated.standing_updates), 2.0 * 10.0 * 8.0, 4.0);
  // Moving again (the velocity UKF's twist above its limits, before a
  // count changes): at the full rate within a few samples.
  EXPECT_GE(decimated.start_updates, 2u * 4u);

  params.stationary_twist_rate_hz = params.twist_rate_hz;
  const auto full = stand_then_drive(params);
  EXPECT_NEAR(static_cast<double>(full.standing_updates), 2.0 * 250.0 * 8.0, 4.0);
  EXPECT_NEAR(full.p_end.x(), 1.4, 0.05);
  // The drive ends where it would have (both 3 cm short of the true 1.4 m:
  // the counts' quantisation; they differ by the standing part's covariance).
  EXPECT_LT((decimated.p_end - full.p_end).norm(), 0.005);
}

TEST(LocalizationPipeline, AStationaryRateAboveTheFullOneIsRefused) {
  LocalizationParams params;
  params.stationary_twist_rate_hz = 500.0;
  const auto errors = params.validate();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("stationary_twist_rate_hz"), std::string::npos);
  EXPECT_NE(errors[0].find("500"), std::string::npos);
}

}  // namespace
}  // namespace we::runtime
