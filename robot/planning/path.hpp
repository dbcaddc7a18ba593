#pragma once

#include <limits>
#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"

namespace we::mapping {
class Costmap;
class FootprintChecker;
}  // namespace we::mapping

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
  /// The planner's own objective value for the path, where it has one (OMPL); NaN else.
  double objective = std::numeric_limits<double>::quiet_NaN();
  bool ok() const { return status == PlanStatus::kFound; }
};

/// Comparable measures of any path on a costmap (used for every planner in
/// the benchmark): length [m]; cost = sum of segment length x (1 +
/// cost_penalty x cell cost / 252), the cost-weighted length the Smac
/// traversal cost is built on; clearance = smallest distance from the
/// footprint's outline at a path pose to the nearest lethal cell [m], to
/// within half a cell.
struct PathMetrics {
  double length_m = 0.0;
  double cost = 0.0;
  double min_clearance_m = 0.0;
  int direction_changes = 0;
  double max_abs_curvature = 0.0;  ///< [1/m], from resampled poses
};
PathMetrics measure(const Path& path, const mapping::FootprintChecker& checker,
                    double cost_penalty);

/// Resamples each segment of constant direction at `spacing_m`, keeping the
/// end points, and fills yaw from the tangent (plus pi when reversing) and
/// the signed curvature from three consecutive points.
Path resample(const Path& path, double spacing_m);

}  // namespace we::planning
