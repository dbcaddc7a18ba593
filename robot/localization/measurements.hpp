#pragma once

#include "robot/geometry/pose.hpp"
#include "robot/time/clock.hpp"

namespace we::localization {

inline constexpr double kStandardGravity = 9.80665;  ///< [m/s^2]

/// Body twist from the track encoders through the forward kinematics.
struct OdometryTwist {
  time::Time stamp{0};
  double vx = 0.0;  ///< [m/s]
  double wz = 0.0;  ///< [rad/s]
};

/// One dual-antenna RTK epoch (NAV-PVT + NAV-RELPOSNED), already in `map`.
struct GnssFix {
  time::Time stamp{0};                                    ///< time of validity on the robot clock
  bool position_valid = false;                            ///< a 3D fix (no fix: nothing to fuse)
  int carr_soln = 0;                                      ///< 0 none, 1 RTK float, 2 RTK fixed
  geometry::Vec3 p_map_antenna = geometry::Vec3::Zero();  ///< main antenna, ENU [m]
  double h_acc_m = 1.0;  ///< the receiver's horizontal and vertical accuracy [m]
  double v_acc_m = 1.0;
  /// Moving-base heading, already as the ENU yaw of the main -> aux baseline
  /// (pi/2 - heading); valid only with a valid heading and RTK fixed.
  bool heading_valid = false;
  double yaw_baseline_rad = 0.0;
  double heading_acc_rad = 1.0;
};

/// A surveyed landmark seen by the robot (a ring registered by perception):
/// where the robot sees it, in base_link, and where the site's survey puts
/// it. Only its horizontal position in map is used (the survey has no height).
struct LandmarkFix {
  time::Time stamp{0};                                      ///< on the robot clock
  geometry::Vec3 p_base_landmark = geometry::Vec3::Zero();  ///< seen, base_link at `stamp` [m]
  geometry::Vec2 p_map_landmark = geometry::Vec2::Zero();   ///< surveyed, map [m]
  /// Horizontal, per axis: the survey, the registration and the odometry
  /// that carried the sighting to `stamp` [m].
  double sigma_m = 0.01;
};

}  // namespace we::localization
