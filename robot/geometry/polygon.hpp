#pragma once

#include <vector>

#include "robot/geometry/pose.hpp"

namespace we::geometry {

/// A simple polygon in the map plane [m], vertices in order, not closed
/// (the last vertex connects back to the first).
using Polygon = std::vector<Vec2>;

/// Even-odd rule point-in-polygon test; points on an edge may go either way.
bool contains(const Polygon& poly, const Vec2& p);
/// Signed area [m^2], positive for counter-clockwise order.
double signed_area(const Polygon& poly);

}  // namespace we::geometry
