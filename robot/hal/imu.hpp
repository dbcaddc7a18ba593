#pragma once

#include <vector>

#include "robot/geometry/pose.hpp"
#include "robot/time/clock.hpp"

namespace we::hal {

/// One sample of the IMU (PhidgetSpatial Precision 3/3/3 at 250 Hz), in the
/// imu frame: angular rate [rad/s], specific force [m/s^2] (reads +g upwards
/// at rest), and the AHRS orientation q_enu_imu (roll and pitch from gravity,
/// yaw integrated from the gyro: it drifts with the gyro bias).
struct ImuSample {
  time::Time stamp{0};
  geometry::Vec3 angular_velocity = geometry::Vec3::Zero();
  geometry::Vec3 specific_force = geometry::Vec3::Zero();
  geometry::Quat orientation = geometry::Quat::Identity();
};

class Imu {
 public:
  virtual ~Imu() = default;
  /// Every sample since the last call, oldest first.
  virtual std::vector<ImuSample> poll() = 0;
};

/// A GNSS receiver's serial output (u-blox UBX/NMEA bytes); decoded by
/// drivers::GnssDecoder.
class GnssReceiver {
 public:
  virtual ~GnssReceiver() = default;
  /// Bytes received since the last call.
  virtual std::vector<std::uint8_t> read() = 0;
};

}  // namespace we::hal
