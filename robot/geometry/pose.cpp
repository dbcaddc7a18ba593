#include "robot/geometry/pose.hpp"

#include <algorithm>
#include <cmath>

namespace we::geometry {

Mat3 rotation_from_rpy(const Rpy& rpy) {
  // Rz(yaw) Ry(pitch) Rx(roll) written out: the UKFs call this for every
  // sigma point, and three AngleAxis products cost three matrix products.
  const double sr = std::sin(rpy.roll), cr = std::cos(rpy.roll);
  const double sp = std::sin(rpy.pitch), cp = std::cos(rpy.pitch);
  const double sy = std::sin(rpy.yaw), cy = std::cos(rpy.yaw);
  Mat3 R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

Rpy rpy_from_rotation(const Mat3& R) {
  // ZYX decomposition; pitch stays in [-pi/2, pi/2] so the result is unique
  // away from gimbal lock (|pitch| = pi/2 is never reached by a ground robot).
  Rpy out;
  out.pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  out.roll = std::atan2(R(2, 1), R(2, 2));
  out.yaw = std::atan2(R(1, 0), R(0, 0));
  return out;
}

Isometry3 make_isometry(const Vec3& t, const Rpy& rpy) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = rotation_from_rpy(rpy);
  T.translation() = t;
  return T;
}

Isometry3 to_isometry(const Pose2& p, double z) {
  return make_isometry(Vec3(p.x, p.y, z), Rpy{0.0, 0.0, p.yaw});
}

Pose2 to_pose2(const Isometry3& T) {
  const Vec3 x_axis = T.linear().col(0);
  return Pose2{T.translation().x(), T.translation().y(), std::atan2(x_axis.y(), x_axis.x())};
}

}  // namespace we::geometry
