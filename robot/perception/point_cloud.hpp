#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"

namespace we::perception {

/// A point cloud in one frame [m], without PCL in the interface: normals are
/// empty or one per point.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;

  bool has_normals() const { return !normals.empty() && normals.size() == points.size(); }
  PointCloud transformed(const geometry::Isometry3& T) const;
};

struct LoadResult {
  PointCloud cloud;
  std::string error;  ///< empty on success; names the file and what was wrong
  bool ok() const { return error.empty(); }
};

/// Reads a PCD (ASCII, binary or binary_compressed) or PLY file through PCL's
/// readers, dropping non-finite points. Fails with a message, never throws.
LoadResult load_point_cloud(const std::filesystem::path& file);

}  // namespace we::perception
