#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"

namespace we::control {

/// Drives a closed loop of waypoints with a turn-then-go law: rotate in place
/// when the bearing error is large (as RPP's rotate-to-heading), otherwise
/// drive with a proportional heading correction and speed that falls with the
/// bearing error. Used for the scripted demo route while no mission runs;
/// missions use Hybrid-A* + Regulated Pure Pursuit.
struct WaypointFollowerParams {
  double cruise_speed_mps = 0.30;      ///< forward speed on straight legs [m/s]
  double max_yaw_rate_rps = 0.8;       ///< yaw-rate limit [rad/s]
  double heading_gain = 1.5;           ///< yaw rate per rad of bearing error [1/s]
  double arrive_radius_m = 0.20;       ///< a waypoint counts as reached inside this [m]
  double rotate_in_place_rad = 0.785;  ///< turn on the spot above this bearing error [rad] (45 deg)

  std::vector<std::string> validate() const;
};

class WaypointFollower {
 public:
  /// Throws std::invalid_argument for invalid params or fewer than 2 waypoints.
  WaypointFollower(const WaypointFollowerParams& params, std::vector<geometry::Vec2> route_map);

  /// Twist command for the current pose estimate T_map_base; advances to the
  /// next waypoint (wrapping around) when the current one is reached.
  kinematics::Twist2 update(const geometry::Pose2& T_map_base);
  std::size_t target_index() const { return index_; }
  std::size_t laps() const { return laps_; }
  const std::vector<geometry::Vec2>& route() const { return route_; }

 private:
  WaypointFollowerParams params_;
  std::vector<geometry::Vec2> route_;
  std::size_t index_ = 0;
  std::size_t laps_ = 0;
};

}  // namespace we::control
