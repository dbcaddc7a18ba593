#pragma once

#include <string>
#include <vector>

#include "robot/mapping/footprint_checker.hpp"
#include "robot/planning/path.hpp"

namespace we::planning {

/// Gradient-descent path smoother (the simple smoother of Nav2's Smac
/// planner): each segment of constant direction is smoothed on its own with
/// the ends fixed; a smoothed segment that collides or turns tighter than
/// the minimum radius is replaced by its unsmoothed version.
struct SmootherParams {
  double w_smooth = 0.3;     ///< pull towards neighbours
  double w_data = 0.2;       ///< pull towards the original point
  double tolerance = 1e-10;  ///< stop when the total change per pass falls below this [m^2]
  int max_iterations = 1000;
  double spacing_m = 0.05;  ///< resampling step before and after smoothing [m]

  std::vector<std::string> validate() const;
};

/// Returns the smoothed, resampled path (yaw, direction and curvature set),
/// or `raw` itself when the smoothed path's sweep would collide.
Path smooth(const Path& raw, const mapping::FootprintChecker& checker, double min_turning_radius_m,
            const SmootherParams& params = {});

}  // namespace we::planning
