#include "robot/control/waypoint_follower.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robot/geometry/angles.hpp"

namespace we::control {

std::vector<std::string> WaypointFollowerParams::validate() const {
  std::vector<std::string> errors;
  auto positive = [&](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      std::ostringstream m;
      m << name << ": must be a positive number (got " << v << ")";
      errors.push_back(m.str());
    }
  };
  positive("cruise_speed_mps", cruise_speed_mps);
  positive("max_yaw_rate_rps", max_yaw_rate_rps);
  positive("heading_gain", heading_gain);
  positive("arrive_radius_m", arrive_radius_m);
  if (!(rotate_in_place_rad > 0.0 && rotate_in_place_rad < geometry::kPi)) {
    std::ostringstream m;
    m << "rotate_in_place_rad: must be within (0, pi) (got " << rotate_in_place_rad << ")";
    errors.push_back(m.str());
  }
  return errors;
}

WaypointFollower::WaypointFollower(const WaypointFollowerParams& params, std::vector<geometry::Vec2> route_map)
    : params_(params), route_(std::move(route_map)) {
  auto errors = params.validate();
  if (route_.size() < 2) errors.push_back("route: needs at least 2 waypoints");
  if (!errors.empty()) {
    std::string msg = "waypoint follower:";
    for (const auto& e : errors) msg += " " + e + ";";
    throw std::invalid_argument(msg);
  }
}

kinematics::Twist2 WaypointFollower::update(const geometry::Pose2& T_map_base) {
  const geometry::Vec2 p(T_map_base.x, T_map_base.y);
  if ((route_[index_] - p).norm() < params_.arrive_radius_m) {
    index_ = (index_ + 1) % route_.size();
    if (index_ == 0) ++laps_;
  }
  const geometry::Vec2 d = route_[index_] - p;
  const double bearing_error = geometry::angle_diff(std::atan2(d.y(), d.x()), T_map_base.yaw);
  kinematics::Twist2 cmd;
  cmd.wz = std::clamp(params_.heading_gain * bearing_error, -params_.max_yaw_rate_rps, params_.max_yaw_rate_rps);
  if (std::abs(bearing_error) < params_.rotate_in_place_rad) {
    // Slow down as the error grows, and near the waypoint so we do not orbit it.
    const double align = std::cos(bearing_error);
    const double approach = std::clamp(d.norm() / (3.0 * params_.arrive_radius_m), 0.3, 1.0);
    cmd.vx = params_.cruise_speed_mps * align * align * approach;
  }
  return cmd;
}

}  // namespace we::control
