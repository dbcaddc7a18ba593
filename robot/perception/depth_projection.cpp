#include "robot/perception/depth_projection.hpp"

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>

namespace we::perception {

PointCloud project_depth(const hal::RgbdFrame& frame, const std::vector<std::uint8_t>& mask,
                         const DepthProjectionParams& params) {
  const auto& K = frame.intrinsics;
  const auto pixels = static_cast<std::size_t>(K.width) * static_cast<std::size_t>(K.height);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  if (frame.depth_m.size() != pixels || (!mask.empty() && mask.size() != pixels)) return {};
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const auto k = static_cast<std::size_t>(v) * static_cast<std::size_t>(K.width) +
                     static_cast<std::size_t>(u);
      if (!mask.empty() && mask[k] == 0) continue;
      const float z = frame.depth_m[k];
      if (!(z > 0.0f)) continue;
      cloud->push_back(pcl::PointXYZ(static_cast<float>((u - K.cx) * z / K.fx),
                                     static_cast<float>((v - K.cy) * z / K.fy), z));
    }
  }
  if (params.outlier_sigma > 0.0 && cloud->size() > static_cast<std::size_t>(params.outlier_neighbours)) {
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(cloud);
    sor.setMeanK(params.outlier_neighbours);
    sor.setStddevMulThresh(params.outlier_sigma);
    pcl::PointCloud<pcl::PointXYZ>::Ptr kept(new pcl::PointCloud<pcl::PointXYZ>);
    sor.filter(*kept);
    cloud = kept;
  }
  if (params.voxel_m > 0.0 && !cloud->empty()) {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(cloud);
    const auto l = static_cast<float>(params.voxel_m);
    grid.setLeafSize(l, l, l);
    pcl::PointCloud<pcl::PointXYZ>::Ptr down(new pcl::PointCloud<pcl::PointXYZ>);
    grid.filter(*down);
    cloud = down;
  }
  PointCloud out;
  out.points.reserve(cloud->size());
  for (const auto& p : *cloud) out.points.emplace_back(p.x, p.y, p.z);
  return out;
}

}  // namespace we::perception
