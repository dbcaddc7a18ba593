#pragma once

#include <memory>
#include <vector>

#include "robot/planning/path.hpp"

namespace we::planning {

/// Reeds-Shepp (forward and reverse) or Dubins (forward only) curves.
enum class CurveKind { kReedsShepp, kDubins };

/// Shortest curves of a minimum turning radius through OMPL's
/// ReedsSheppStateSpace and DubinsStateSpace (kept out of this header so
/// that OMPL stays inside planning's .cpp files).
class SteeringCurve {
 public:
  SteeringCurve(CurveKind kind, double turning_radius_m);
  ~SteeringCurve();
  SteeringCurve(const SteeringCurve&) = delete;
  SteeringCurve& operator=(const SteeringCurve&) = delete;

  /// Length of the shortest curve from `from` to `to` [m].
  double distance(const geometry::Pose2& from, const geometry::Pose2& to) const;
  /// Poses along the shortest curve every `step_m` (end included); `reverse`
  /// is set on poses reached by driving backwards (never for Dubins).
  Path sample(const geometry::Pose2& from, const geometry::Pose2& to, double step_m) const;
  double turning_radius() const { return radius_; }
  CurveKind kind() const { return kind_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  CurveKind kind_;
  double radius_;
};

/// Curve lengths to a goal at the origin, tabulated over relative positions
/// in a window around the goal and every heading bin (Smac's
/// distance-heuristic lookup table). Outside the window the Euclidean
/// distance (a lower bound) is used. Tables are shared between planners with
/// the same geometry.
class DistanceTable {
 public:
  DistanceTable(CurveKind kind, double turning_radius_m, double half_window_m, double cell_m,
                int angle_bins);
  /// Distance from (x, y, bin) relative to a goal at the origin facing +x.
  double lookup(double x_rel, double y_rel, int rel_bin) const;

 private:
  std::shared_ptr<const std::vector<float>> table_;
  double half_window_;
  double cell_;
  int bins_;
  int side_;
};

}  // namespace we::planning
