#pragma once

#include <string>
#include <vector>

#include "robot/geometry/triangle_mesh.hpp"
#include "robot/site/site.hpp"

namespace we::site {

/// The parametric collar: a PVC pipe pressed into the peat, standing
/// `height_m` above the ground, its rim rounded to a half circle across the
/// wall (the spherical top profile the chamber gasket seals on). The twin
/// renders this model and perception registers against the same model, so
/// the two can only disagree where the sensor does.
struct CollarGeometry {
  double inner_diameter_m = 0.20;  ///< PVC pipe inner diameter [m]
  double wall_thickness_m = 0.006;
  double height_m = 0.05;          ///< rim top above the ground [m]
  int segments = 72;               ///< around the axis
  int rim_steps = 6;               ///< across the rounded rim

  std::vector<std::string> validate() const;
};

CollarGeometry collar_geometry(const Ring& ring);

/// The visible part of the collar in its own frame: origin on the ground at
/// the axis, z up the axis. Inner wall, rounded rim and outer wall, from the
/// ground to the top; no bottom (it is in the peat). Throws
/// std::invalid_argument for invalid geometry.
geometry::TriangleMesh collar_mesh(const CollarGeometry& g);

}  // namespace we::site
