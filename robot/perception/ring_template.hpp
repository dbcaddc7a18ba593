#pragma once

#include <cstdint>

#include "robot/perception/point_cloud.hpp"
#include "robot/site/collar_model.hpp"

namespace we::perception {

/// The registration template: points sampled uniformly by area (seeded) on
/// site::collar_mesh, the same model the twin renders, with the face normals.
/// In the collar frame: origin on the ground at the axis, z up the axis.
PointCloud ring_template(const site::CollarGeometry& collar, double points_per_cm2 = 4.0,
                         std::uint64_t seed = 1);

}  // namespace we::perception
