#include "robot/site/collar_model.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::site {

std::vector<std::string> CollarGeometry::validate() const {
  std::vector<std::string> errors;
  if (!(inner_diameter_m > 0.05 && inner_diameter_m < 1.0))
    common::fail(errors, "inner_diameter_m", "must be within (0.05, 1) m", inner_diameter_m);
  if (!(wall_thickness_m > 0.001 && wall_thickness_m < 0.05))
    common::fail(errors, "wall_thickness_m", "must be within (0.001, 0.05) m", wall_thickness_m);
  if (!(height_m > wall_thickness_m && height_m < 0.5))
    common::fail(errors, "height_m", "must be within (wall thickness, 0.5) m", height_m);
  if (segments < 8) common::fail(errors, "segments", "must be at least 8", segments);
  if (rim_steps < 2) common::fail(errors, "rim_steps", "must be at least 2", rim_steps);
  return errors;
}

CollarGeometry collar_geometry(const Ring& ring) {
  CollarGeometry g;
  g.inner_diameter_m = ring.inner_diameter_m;
  g.height_m = std::max(ring.collar_height_m, 2.0 * g.wall_thickness_m);
  return g;
}

geometry::TriangleMesh collar_mesh(const CollarGeometry& g) {
  if (auto errors = g.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("collar", errors));
  constexpr double kPi = std::numbers::pi;
  // The profile in the (r, z) half-plane, from the inner foot over the rim to
  // the outer foot.
  const double ri = 0.5 * g.inner_diameter_m;
  const double w = g.wall_thickness_m;
  const double rc = ri + 0.5 * w;  // rim centre
  const double zc = g.height_m - 0.5 * w;
  std::vector<std::pair<double, double>> profile;
  profile.emplace_back(ri, 0.0);
  for (int k = 0; k <= g.rim_steps; ++k) {
    const double a = kPi - kPi * k / g.rim_steps;  // from the inner side over the top
    profile.emplace_back(rc + 0.5 * w * std::cos(a), zc + 0.5 * w * std::sin(a));
  }
  profile.emplace_back(ri + w, 0.0);

  geometry::TriangleMesh mesh;
  const auto n = static_cast<std::uint32_t>(g.segments);
  const auto m = static_cast<std::uint32_t>(profile.size());
  for (std::uint32_t s = 0; s < n; ++s) {
    const double phi = 2.0 * kPi * s / n;
    for (const auto& [r, z] : profile)
      mesh.vertices.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  // Quads between neighbouring meridians; winding so the normals point away
  // from the wall material (inward on the inner wall, outward on the outer).
  for (std::uint32_t s = 0; s < n; ++s) {
    const std::uint32_t a = s * m, b = ((s + 1) % n) * m;
    for (std::uint32_t k = 0; k + 1 < m; ++k) {
      mesh.triangles.push_back({a + k, a + k + 1, b + k});
      mesh.triangles.push_back({b + k, a + k + 1, b + k + 1});
    }
  }
  return mesh;
}

}  // namespace we::site
