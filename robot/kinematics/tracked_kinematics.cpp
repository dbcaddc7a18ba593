#include "robot/kinematics/tracked_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"

namespace we::kinematics {

namespace {
constexpr double kRadPerSecPerRpm = 2.0 * std::numbers::pi / 60.0;
using common::require_positive;
}  // namespace

std::vector<std::string> TrackedKinematicsParams::validate() const {
  std::vector<std::string> errors;
  require_positive(errors, "track_separation_m", track_separation_m);
  require_positive(errors, "sprocket_radius_m", sprocket_radius_m);
  require_positive(errors, "gear_ratio", gear_ratio);
  require_positive(errors, "max_motor_rpm", max_motor_rpm);
  return errors;
}

TrackedKinematics::TrackedKinematics(const TrackedKinematicsParams& params) : params_(params) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("kinematics", errors));
}

double TrackedKinematics::track_speed(double motor_rpm) const {
  return motor_rpm / params_.gear_ratio * kRadPerSecPerRpm * params_.sprocket_radius_m;
}

TrackRpm TrackedKinematics::inverse(const Twist2& cmd) const {
  const double half_b = 0.5 * params_.track_separation_m;
  const double omega_l =
      (cmd.vx - half_b * cmd.wz) / params_.sprocket_radius_m;  // sprocket [rad/s]
  const double omega_r = (cmd.vx + half_b * cmd.wz) / params_.sprocket_radius_m;
  TrackRpm out;
  out.left = omega_l / kRadPerSecPerRpm * params_.gear_ratio;
  out.right = omega_r / kRadPerSecPerRpm * params_.gear_ratio;
  const double peak = std::max(std::abs(out.left), std::abs(out.right));
  if (peak > params_.max_motor_rpm) {
    const double s = params_.max_motor_rpm / peak;
    out.left *= s;
    out.right *= s;
    out.saturated = true;
  }
  return out;
}

Twist2 TrackedKinematics::forward(double left_motor_rpm, double right_motor_rpm) const {
  const double v_l = track_speed(left_motor_rpm);
  const double v_r = track_speed(right_motor_rpm);
  return Twist2{0.5 * (v_l + v_r), (v_r - v_l) / params_.track_separation_m};
}

geometry::Pose2 integrate(const geometry::Pose2& start, const Twist2& twist, double dt) {
  geometry::Pose2 out = start;
  const double dtheta = twist.wz * dt;
  if (std::abs(dtheta) < 1e-9) {
    // Straight segment (second-order midpoint to stay exact as dtheta -> 0).
    const double mid = start.yaw + 0.5 * dtheta;
    out.x += twist.vx * dt * std::cos(mid);
    out.y += twist.vx * dt * std::sin(mid);
  } else {
    const double radius = twist.vx / twist.wz;
    out.x += radius * (std::sin(start.yaw + dtheta) - std::sin(start.yaw));
    out.y -= radius * (std::cos(start.yaw + dtheta) - std::cos(start.yaw));
  }
  out.yaw = geometry::wrap_angle(start.yaw + dtheta);
  return out;
}

}  // namespace we::kinematics
