#pragma once

#include <optional>
#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"
#include "robot/mapping/footprint_checker.hpp"

namespace we::planning {

/// Where to stop before a ring so that the final TCP alignment is a short
/// straight move (paper: about 0.45 m between staging pose and target).
struct StagingParams {
  double tcp_distance_m = 0.45;        ///< TCP to ring centre at the staging pose [m]
  double tcp_offset_x_m = 0.60;        ///< TCP ahead of base_link (the tcp frame) [m]
  double final_tcp_distance_m = 0.10;  ///< the approach is checked until the TCP is this close [m]
  int headings = 72;                   ///< candidate approach headings around the ring
  double approach_step_m = 0.05;       ///< spacing of the approach checks [m]
  /// Cost units (of 252) a heading pays per radian away from the preferred
  /// one: clearance against the length of the trip there.
  double heading_weight = 1.6;

  std::vector<std::string> validate() const;
};

struct StagingPose {
  geometry::Pose2 T_map_base;  ///< the staging pose of base_link
  double max_cost = 0.0;       ///< highest cell cost on the straight approach [0, 252]
};

/// The collision-free staging pose whose straight approach to the ring has
/// the most clearance (lowest highest cost); ties go to the heading closest
/// to `preferred_yaw` (e.g. the bearing from the robot). Empty when every
/// heading is blocked.
std::optional<StagingPose> staging_pose(const geometry::Vec2& ring_map,
                                        const mapping::FootprintChecker& checker,
                                        const StagingParams& params, double preferred_yaw);

}  // namespace we::planning
