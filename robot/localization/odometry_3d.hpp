#pragma once

#include "robot/geometry/pose.hpp"

namespace we::localization {

/// Dead reckoning in 3D: the body twist rotated by the attitude, with roll
/// and pitch taken from the IMU's AHRS (gravity makes them absolute) and yaw
/// integrated from the body rates through the ZYX Euler kinematics. On peat
/// bumps this keeps the height and stops pitch from shortening the path.
class Odometry3d {
 public:
  explicit Odometry3d(const geometry::Isometry3& T_start = geometry::Isometry3::Identity());

  /// Advances by `dt` [s] with body velocity `v` [m/s] and rates `w` [rad/s]
  /// (base_link), roll and pitch [rad] from the IMU.
  void integrate(const geometry::Vec3& v, const geometry::Vec3& w, double roll, double pitch,
                 double dt);
  geometry::Isometry3 pose() const;
  double yaw() const { return yaw_; }

 private:
  geometry::Vec3 p_;
  double roll_ = 0.0, pitch_ = 0.0, yaw_ = 0.0;
};

}  // namespace we::localization
