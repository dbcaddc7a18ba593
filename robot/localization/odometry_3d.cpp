#include "robot/localization/odometry_3d.hpp"

#include <cmath>

#include "robot/geometry/angles.hpp"

namespace we::localization {

Odometry3d::Odometry3d(const geometry::Isometry3& T_start) : p_(T_start.translation()) {
  const auto rpy = geometry::rpy_from_rotation(T_start.linear());
  roll_ = rpy.roll;
  pitch_ = rpy.pitch;
  yaw_ = rpy.yaw;
}

void Odometry3d::integrate(const geometry::Vec3& v, const geometry::Vec3& w, double roll,
                           double pitch, double dt) {
  // Midpoint in attitude: the rotation over the step is applied half before.
  const double sr = std::sin(roll), cr = std::cos(roll);
  const double yaw_rate = (sr * w.y() + cr * w.z()) / std::cos(pitch);
  const double yaw_mid = yaw_ + 0.5 * yaw_rate * dt;
  p_ += geometry::rotation_from_rpy({roll, pitch, yaw_mid}) * v * dt;
  roll_ = roll;
  pitch_ = pitch;
  yaw_ = geometry::wrap_angle(yaw_ + yaw_rate * dt);
}

geometry::Isometry3 Odometry3d::pose() const {
  return geometry::make_isometry(p_, {roll_, pitch_, yaw_});
}

}  // namespace we::localization
