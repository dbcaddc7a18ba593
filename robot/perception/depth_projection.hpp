#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "robot/hal/camera.hpp"
#include "robot/perception/point_cloud.hpp"

namespace we::perception {

struct DepthProjectionParams {
  double voxel_m = 0.003;    ///< downsampling leaf [m]; 0 keeps every point
  int outlier_neighbours = 12;  ///< statistical outlier removal: neighbours considered
  double outlier_sigma = 2.0;   ///< and the distance threshold in standard deviations; 0: off

  std::vector<std::string> validate() const;
};

/// Masked depth pixels -> 3D points in the camera's optical frame through the
/// pinhole intrinsics (x = (u - cx) z / fx, y = (v - cy) z / fy), then
/// statistical outlier removal (PCL's rule) and voxel downsampling (PCL). `mask` may be
/// empty (every pixel); pixels without depth (0) are skipped.
PointCloud project_depth(const hal::RgbdFrame& frame, const std::vector<std::uint8_t>& mask,
                         const DepthProjectionParams& params = {});

}  // namespace we::perception
