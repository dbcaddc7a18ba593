#include "robot/perception/point_cloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>

namespace we::perception {

PointCloud PointCloud::transformed(const geometry::Isometry3& T) const {
  const Eigen::Isometry3f Tf = T.cast<float>();
  PointCloud out;
  out.points.reserve(points.size());
  for (const auto& p : points) out.points.push_back(Tf * p);
  if (has_normals()) {
    out.normals.reserve(normals.size());
    for (const auto& n : normals) out.normals.push_back(Tf.linear() * n);
  }
  return out;
}

LoadResult load_point_cloud(const std::filesystem::path& file) {
  LoadResult r;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    r.error = file.string() + ": no such file";
    return r;
  }
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  // PCL's readers print their own complaints; ours are the ones that count.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  if (ext == ".pcd") {
    rc = pcl::io::loadPCDFile(file.string(), blob);
  } else if (ext == ".ply") {
    rc = pcl::io::loadPLYFile(file.string(), blob);
  } else {
    r.error = file.string() + ": expected a .pcd or .ply file (got '" + ext + "')";
    return r;
  }
  if (rc < 0) {
    r.error = file.string() + ": not a readable " + ext.substr(1) + " point cloud";
    return r;
  }
  auto has = [&](const char* name) {
    return std::any_of(blob.fields.begin(), blob.fields.end(),
                       [&](const pcl::PCLPointField& f) { return f.name == name; });
  };
  if (!has("x") || !has("y") || !has("z")) {
    r.error = file.string() + ": has no x, y, z fields";
    return r;
  }
  // PCL's conversion takes the first point's address of the cloud it sizes
  // from width x height (undefined for none) and copies rows of row_step
  // from the blob without checking the blob holds them.
  const std::uint64_t points = std::uint64_t{blob.width} * blob.height;
  if (points == 0) {
    r.error = file.string() + ": holds no points";
    return r;
  }
  if (std::uint64_t{blob.row_step} < std::uint64_t{blob.point_step} * blob.width ||
      blob.data.size() < std::uint64_t{blob.row_step} * blob.height) {
    r.error = file.string() + ": the data is shorter than its header says (" +
              std::to_string(blob.width) + " x " + std::to_string(blob.height) + " points of " +
              std::to_string(blob.point_step) + " bytes, " + std::to_string(blob.data.size()) +
              " bytes)";
    return r;
  }
  const bool normals = has("normal_x") && has("normal_y") && has("normal_z");
  if (normals) {
    pcl::PointCloud<pcl::PointNormal> c;
    pcl::fromPCLPointCloud2(blob, c);
    for (const auto& p : c) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      r.cloud.points.emplace_back(p.x, p.y, p.z);
      r.cloud.normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
    }
  } else {
    pcl::PointCloud<pcl::PointXYZ> c;
    pcl::fromPCLPointCloud2(blob, c);
    for (const auto& p : c) {
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
        r.cloud.points.emplace_back(p.x, p.y, p.z);
    }
  }
  if (r.cloud.points.empty()) r.error = file.string() + ": holds no finite points";
  return r;
}

}  // namespace we::perception
