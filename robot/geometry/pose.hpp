#pragma once

#include <Eigen/Geometry>

namespace we::geometry {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
/// Rigid transform. Named T_a_b: the pose of frame b in frame a; it maps points
/// expressed in b into a (p_a = T_a_b * p_b).
using Isometry3 = Eigen::Isometry3d;

/// Roll, pitch, yaw [rad] of the ZYX (yaw, then pitch, then roll) convention
/// used by REP-103.
struct Rpy {
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
};

/// Planar pose in a named frame: position [m] and heading [rad] (x forward,
/// counter-clockwise positive, 0 = +x axis = east in map).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

Mat3 rotation_from_rpy(const Rpy& rpy);
Rpy rpy_from_rotation(const Mat3& R);
Isometry3 make_isometry(const Vec3& t, const Rpy& rpy);
/// Lifts a planar pose into 3D at height z with zero roll and pitch.
Isometry3 to_isometry(const Pose2& p, double z = 0.0);
/// Projects a 3D pose onto the plane (x, y, yaw).
Pose2 to_pose2(const Isometry3& T);

}  // namespace we::geometry
