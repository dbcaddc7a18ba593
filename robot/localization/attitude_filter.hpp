#pragma once

#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"

namespace we::localization {

/// Roll and pitch from the raw IMU samples, as the PhidgetSpatial's own
/// AHRS would give them but without its error under acceleration: a
/// complementary filter on SO(3) (Mahony, Hamel and Pflimlin 2008) whose
/// reference is the specific force less the body's own acceleration (the
/// centripetal v x w of a turn and the speeding up along the track, which
/// the robot knows from its twist), so a turn at 0.5 m/s and 1 rad/s does
/// not lean it by 2.9 deg. Its integral term learns the gyro bias.
struct AttitudeFilterParams {
  double kp = 0.2;            ///< pull towards gravity: a crossover of about 5 s [rad/s]
  double ki = 0.002;          ///< gyro bias learning [rad/s^2]
  double max_bias_dps = 0.5;  ///< the learned bias is held within this [deg/s]
  /// A sample whose compensated specific force is this far from g (a
  /// shock, a track hitting a root) does not correct the attitude [m/s^2].
  double accel_gate_mps2 = 1.5;

  std::vector<std::string> validate() const;
};

class AttitudeFilter {
 public:
  /// Throws std::invalid_argument for invalid params.
  explicit AttitudeFilter(const AttitudeFilterParams& params = {});

  /// One sample: body rates [rad/s] and specific force [m/s^2] in the IMU
  /// frame, `a_motion` the body's acceleration in the same frame (what the
  /// accelerometer feels besides gravity) [m/s^2], `dt` since the last [s].
  /// The first sample sets roll and pitch from the specific force.
  void update(const geometry::Vec3& gyro, const geometry::Vec3& specific_force,
              const geometry::Vec3& a_motion, double dt);
  bool initialised() const { return initialised_; }
  /// q_enu_imu; the yaw is the gyro's integral from 0 (no magnetometer).
  const geometry::Quat& orientation() const { return q_; }
  /// The learned gyro bias [rad/s].
  const geometry::Vec3& gyro_bias() const { return bias_; }

 private:
  AttitudeFilterParams params_;
  geometry::Quat q_ = geometry::Quat::Identity();
  geometry::Vec3 bias_ = geometry::Vec3::Zero();
  bool initialised_ = false;
};

}  // namespace we::localization
