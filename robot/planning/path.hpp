#pragma once

#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"

namespace we::mapping {
class Costmap;
}

namespace we::planning {

/// One pose of a planned path in the map frame.
struct PathPose {
  double x = 0.0;          ///< [m]
  double y = 0.0;          ///< [m]
  double yaw = 0.0;        ///< heading of base_link [rad]
  bool reverse = false;    ///< driven backwards into this pose
  double curvature = 0.0;  ///< signed [1/m], filled by resample()
};
using Path = std::vector<PathPose>;

enum class PlanStatus {
  kFound,
  kNoPath,            ///< start and goal are not connected
  kStartInCollision,  ///< includes a start outside the map
  kGoalInCollision,   ///< includes a goal outside the map
  kTimeout,
  kIterationLimit,
  kCancelled,
};
const char* to_string(PlanStatus status);

struct PlanResult {
  PlanStatus status = PlanStatus::kNoPath;
  Path path;
  int iterations = 0;
  double time_s = 0.0;
  std::string message;
  bool ok() const { return status == PlanStatus::kFound; }
};

/// Comparable measures of any path on a costmap (used for every planner in
/// the benchmark): length [m]; cost = sum of segment length x (1 +
/// cost_penalty x cell cost / 252), the cost-weighted length the Smac
/// traversal cost is built on; clearance = smallest distance from a path
/// pose to the nearest lethal cell [m].
struct PathMetrics {
  double length_m = 0.0;
  double cost = 0.0;
  double min_clearance_m = 0.0;
  int direction_changes = 0;
  double max_abs_curvature = 0.0;  ///< [1/m], from resampled poses
};
PathMetrics measure(const Path& path, const mapping::Costmap& map, double cost_penalty);

/// Resamples each segment of constant direction at `spacing_m`, keeping the
/// end points, and fills yaw from the tangent (plus pi when reversing) and
/// the signed curvature from three consecutive points.
Path resample(const Path& path, double spacing_m);

}  // namespace we::planning
