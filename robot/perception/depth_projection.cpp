#include "robot/perception/depth_projection.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>

#include <cmath>

#include "robot/common/checks.hpp"
#include "robot/perception/nearest_neighbours.hpp"

namespace we::perception {

namespace {

// Statistical outlier removal as PCL's StatisticalOutlierRemoval does it:
// each point's mean distance to its k nearest neighbours (itself excluded);
// points whose mean exceeds the mean over all points by more than `sigma`
// standard deviations go. Written over nanoflann because PCL's filter runs
// its k-d tree through FLANN at ~5 us a query, 10 ms of a 40 ms frame on a
// collar's 2000 points, where this takes about 1 ms.
std::vector<Eigen::Vector3f> remove_outliers(std::vector<Eigen::Vector3f> points, int k,
                                             double sigma) {
  if (points.size() <= static_cast<std::size_t>(k)) return points;
  const NearestNeighbours tree(points);
  std::vector<double> mean_d(points.size());
  std::vector<NearestNeighbours::Hit> hits;
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    tree.nearest_k(points[i], static_cast<std::size_t>(k) + 1, hits);
    double d = 0.0;
    for (std::size_t j = 1; j < hits.size(); ++j) d += std::sqrt(hits[j].distance2);
    mean_d[i] = hits.size() > 1 ? d / static_cast<double>(hits.size() - 1) : 0.0;
    sum += mean_d[i];
    sum2 += mean_d[i] * mean_d[i];
  }
  const double n = static_cast<double>(points.size());
  const double mean = sum / n;
  const double stddev = std::sqrt(std::max(0.0, (sum2 - sum * mean) / (n - 1.0)));
  const double limit = mean + sigma * stddev;
  std::vector<Eigen::Vector3f> kept;
  kept.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (mean_d[i] <= limit) kept.push_back(points[i]);
  return kept;
}

}  // namespace

std::vector<std::string> DepthProjectionParams::validate() const {
  std::vector<std::string> e;
  common::require_non_negative(e, "voxel_m", voxel_m);
  common::require_positive(e, "outlier_neighbours", outlier_neighbours);
  common::require_non_negative(e, "outlier_sigma", outlier_sigma);
  return e;
}

PointCloud project_depth(const hal::RgbdFrame& frame, const std::vector<std::uint8_t>& mask,
                         const DepthProjectionParams& params) {
  const auto& K = frame.intrinsics;
  const auto pixels = static_cast<std::size_t>(K.width) * static_cast<std::size_t>(K.height);
  if (frame.depth_m.size() != pixels || (!mask.empty() && mask.size() != pixels)) return {};
  std::vector<Eigen::Vector3f> points;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const auto k = static_cast<std::size_t>(v) * static_cast<std::size_t>(K.width) +
                     static_cast<std::size_t>(u);
      if (!mask.empty() && mask[k] == 0) continue;
      const float z = frame.depth_m[k];
      if (!(z > 0.0f)) continue;
      points.emplace_back(static_cast<float>((u - K.cx) * z / K.fx),
                          static_cast<float>((v - K.cy) * z / K.fy), z);
    }
  }
  if (params.outlier_sigma > 0.0)
    points = remove_outliers(std::move(points), params.outlier_neighbours, params.outlier_sigma);
  PointCloud out;
  if (params.voxel_m > 0.0 && !points.empty()) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->reserve(points.size());
    for (const auto& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(cloud);
    const auto l = static_cast<float>(params.voxel_m);
    grid.setLeafSize(l, l, l);
    pcl::PointCloud<pcl::PointXYZ> down;
    grid.filter(down);
    out.points.reserve(down.size());
    for (const auto& p : down) out.points.emplace_back(p.x, p.y, p.z);
  } else {
    out.points = std::move(points);
  }
  return out;
}

}  // namespace we::perception
