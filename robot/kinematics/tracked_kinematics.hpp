#pragma once

#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"

namespace we::kinematics {

/// Chassis geometry of the tracked base, modelled as differential drive
/// (paper, section "Kinematic Model and Odometry").
struct TrackedKinematicsParams {
  double track_separation_m = 0.56;  ///< b: distance between the track centre lines [m]
  double sprocket_radius_m = 0.10;   ///< r: equivalent sprocket radius [m]
  double gear_ratio = 30.0;          ///< motor revolutions per sprocket revolution (1:30 gearbox)
  double max_motor_rpm = 3000.0;     ///< motor-side speed limit [r/min]

  std::vector<std::string> validate() const;
};

/// Planar body twist in base_link: forward speed [m/s], yaw rate [rad/s].
struct Twist2 {
  double vx = 0.0;
  double wz = 0.0;
};

/// Motor speeds [r/min] on the motor side of the gearbox, positive forward.
struct TrackRpm {
  double left = 0.0;
  double right = 0.0;
  bool saturated = false;  ///< true when the command was scaled down to the limit
};

/// Inverse and forward kinematics of the paper:
///   omega_L = (Vx - b/2 * yaw_rate) / r,  omega_R = (Vx + b/2 * yaw_rate) / r
///   Vx = (v_L + v_R) / 2,                 yaw_rate = (v_R - v_L) / b
/// with sprocket speeds converted to motor r/min through the gear ratio.
class TrackedKinematics {
 public:
  /// Throws std::invalid_argument listing every invalid field.
  explicit TrackedKinematics(const TrackedKinematicsParams& params);

  /// Commanded twist -> motor r/min. If either side would exceed the motor
  /// limit both are scaled by the same factor, which keeps the curvature.
  TrackRpm inverse(const Twist2& cmd) const;
  /// Measured motor r/min -> twist.
  Twist2 forward(double left_motor_rpm, double right_motor_rpm) const;
  /// Motor r/min -> linear track speed [m/s].
  double track_speed(double motor_rpm) const;
  /// Fastest forward speed the motor limit allows [m/s].
  double max_speed() const { return track_speed(params_.max_motor_rpm); }
  const TrackedKinematicsParams& params() const { return params_; }

 private:
  TrackedKinematicsParams params_;
};

/// Planar dead reckoning from a body twist: exact integration along a circular
/// arc over each step (constant twist during dt).
geometry::Pose2 integrate(const geometry::Pose2& start, const Twist2& twist, double dt);

}  // namespace we::kinematics
