#pragma once

#include <vector>

#include "robot/mapping/costmap.hpp"

namespace we::mapping {

/// Collision checks of the rectangular footprint with cell offsets
/// precomputed for each of `angle_bins` headings (Smac-style). A pose is
/// checked in full only when its centre cell costs at least the
/// possibly-inscribed cost; below it no heading can reach a lethal cell.
class FootprintChecker {
 public:
  /// Keeps a reference to `map`, which must outlive the checker.
  FootprintChecker(const Costmap& map, int angle_bins);

  /// True if the footprint at (x, y) [m, map] with heading bin `bin` touches
  /// a lethal cell or leaves the map.
  bool collides(double x, double y, int bin) const;
  /// The same for a continuous heading [rad].
  bool collides(double x, double y, double yaw) const;
  int bin_of(double yaw) const;
  int angle_bins() const { return bins_; }
  const Costmap& map() const { return map_; }

 private:
  struct Offset {
    int dx;
    int dy;
  };
  const Costmap& map_;
  int bins_;
  std::vector<std::vector<Offset>> offsets_;  // per bin, relative to the centre cell
};

}  // namespace we::mapping
