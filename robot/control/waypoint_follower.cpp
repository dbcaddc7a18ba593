#include "robot/control/waypoint_follower.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"

namespace we::control {

std::vector<std::string> WaypointFollowerParams::validate() const {
  std::vector<std::string> errors;
  common::require_positive(errors, "cruise_speed_mps", cruise_speed_mps);
  common::require_positive(errors, "max_yaw_rate_rps", max_yaw_rate_rps);
  common::require_positive(errors, "heading_gain", heading_gain);
  common::require_positive(errors, "arrive_radius_m", arrive_radius_m);
  if (!(rotate_in_place_rad > 0.0 && rotate_in_place_rad < geometry::kPi)) {
    common::fail(errors, "rotate_in_place_rad", "must be within (0, pi)", rotate_in_place_rad);
  }
  return errors;
}

WaypointFollower::WaypointFollower(const WaypointFollowerParams& params,
                                   std::vector<geometry::Vec2> route_map)
    : params_(params), route_(std::move(route_map)) {
  auto errors = params.validate();
  if (route_.size() < 2) errors.push_back("route: needs at least 2 waypoints");
  if (!errors.empty())
    throw std::invalid_argument(common::join_errors("waypoint follower", errors));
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
  cmd.wz = std::clamp(params_.heading_gain * bearing_error, -params_.max_yaw_rate_rps,
                      params_.max_yaw_rate_rps);
  if (std::abs(bearing_error) < params_.rotate_in_place_rad) {
    // Slow down as the error grows, and near the waypoint so we do not orbit it.
    const double align = std::cos(bearing_error);
    const double approach = std::clamp(d.norm() / (3.0 * params_.arrive_radius_m), 0.3, 1.0);
    cmd.vx = params_.cruise_speed_mps * align * align * approach;
  }
  return cmd;
}

}  // namespace we::control
