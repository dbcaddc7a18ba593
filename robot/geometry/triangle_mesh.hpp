#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "robot/geometry/pose.hpp"

namespace we::geometry {

/// An indexed triangle mesh in one frame [m]; triangles wind counter-clockwise
/// seen from outside (normals point out).
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  Vec3 normal(std::size_t triangle) const {
    const auto& t = triangles[triangle];
    return (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).normalized();
  }
  double area(std::size_t triangle) const {
    const auto& t = triangles[triangle];
    return 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  }
};

}  // namespace we::geometry
