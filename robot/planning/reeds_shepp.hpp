#pragma once

#include <memory>
#include <vector>

#include "robot/planning/path.hpp"

namespace we::planning {

/// Reeds-Shepp curves through OMPL's ReedsSheppStateSpace (kept out of this
/// header so that OMPL stays inside planning's .cpp files).
class ReedsShepp {
 public:
  explicit ReedsShepp(double turning_radius_m);
  ~ReedsShepp();
  ReedsShepp(const ReedsShepp&) = delete;
  ReedsShepp& operator=(const ReedsShepp&) = delete;

  /// Length of the shortest Reeds-Shepp path [m].
  double distance(const geometry::Pose2& from, const geometry::Pose2& to) const;
  /// Poses along the shortest path every `step_m` (end included); `reverse`
  /// is set on poses reached by driving backwards.
  Path sample(const geometry::Pose2& from, const geometry::Pose2& to, double step_m) const;
  double turning_radius() const { return radius_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double radius_;
};

/// Reeds-Shepp distances to a goal at the origin, tabulated over relative
/// positions in a window around the goal and every heading bin (Smac's
/// distance-heuristic lookup table). Outside the window the Euclidean
/// distance (a lower bound) is used. Tables are shared between planners with
/// the same geometry.
class DistanceTable {
 public:
  DistanceTable(double turning_radius_m, double half_window_m, double cell_m, int angle_bins);
  /// RS distance from (x, y, bin) relative to a goal at the origin facing +x.
  double lookup(double x_rel, double y_rel, int rel_bin) const;

 private:
  std::shared_ptr<const std::vector<float>> table_;
  double half_window_;
  double cell_;
  int bins_;
  int side_;
};

}  // namespace we::planning
