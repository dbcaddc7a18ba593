#pragma once

#include <span>
#include <vector>

#include "robot/geometry/pose.hpp"
#include "robot/mapping/costmap.hpp"

namespace we::mapping {

/// Collision checks of the rectangular footprint on a costmap, at any
/// continuous pose. "Collides" means, for every check here: the centre of a
/// lethal cell lies inside the footprint rectangle grown by half a cell
/// (obstacles are rasterised by cell centre, so their edges may stand half a
/// cell out) plus `margin_m`, or the footprint leaves the map. The planner
/// keeps a margin the controller does not, so that tracking and
/// localisation errors of a few centimetres never make a planned path look
/// blocked to the controller's look-ahead. A pose is tested cell by cell
/// only when its centre cell costs at least the possibly-inscribed cost;
/// below it no heading can reach a lethal cell.
class FootprintChecker {
 public:
  /// Keeps a reference to `map`, which must outlive the checker.
  /// `angle_bins` is the planner's heading quantisation (for bin_of()).
  /// `margin_m` >= -half a cell; at -half a cell the rectangle is not grown
  /// at all (the strict test, for escaping a near-contact).
  FootprintChecker(const Costmap& map, int angle_bins, double margin_m = 0.0);

  /// True if the footprint at (x, y) [m, map] with heading `yaw` [rad] collides.
  bool collides(double x, double y, double yaw) const;
  /// The same at the heading of bin `bin`.
  bool collides(double x, double y, int bin) const;

  /// True if the footprint collides anywhere along the motion through
  /// `poses` (map frame), interpolated linearly in position and heading
  /// between consecutive poses: every pose the body passes through, not
  /// only the given ones. `first_known_free` skips the check of poses[0] (a
  /// search node already checked). Conservative advancement on the
  /// costmap's distance field: the body moves in steps shorter than its
  /// clearance, so a step cannot reach a lethal cell; only within half a
  /// cell of one are poses checked a quarter cell apart.
  /// `start_free_travel`, when >= 0, is free_travel(poses[0]) already known.
  bool motion_collides(std::span<const geometry::Pose2> poses, bool first_known_free,
                       double start_free_travel = -1.0) const;
  /// The longest any point of the body moves along `poses` (an upper bound)
  /// [m]: translation plus the circumscribed radius times the turn, summed.
  double travel(std::span<const geometry::Pose2> poses) const;

  /// A lower bound of how far [m] the footprint at `p` can move (no point of
  /// it farther than this) and stay free, if `p` is free: its outline's
  /// distance to the lethal cells and the map's edge, less the padding.
  double free_travel(const geometry::Pose2& p) const;

  /// Distance from the footprint's outline to the nearest lethal cell centre
  /// (or the map's edge) [m], to within half a cell; 0 when it collides.
  double clearance(double x, double y, double yaw) const;

  int bin_of(double yaw) const;
  double bin_yaw(int bin) const;
  int angle_bins() const { return bins_; }
  const Costmap& map() const { return map_; }
  double padding_m() const { return padding_m_; }

 private:
  bool collides_exact(double x, double y, double yaw) const;

  const Costmap& map_;
  int bins_;
  double padding_m_;
  double circumscribed_m_;
  std::vector<geometry::Vec2> outline_;  // points along the outline, base_link
  double outline_spacing_m_;
};

}  // namespace we::mapping
