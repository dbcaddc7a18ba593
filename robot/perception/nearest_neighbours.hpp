#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace we::perception {

/// Exact nearest-neighbour queries on a fixed 3D point set, through
/// nanoflann's k-d tree. PCL's KdTreeFLANN answers one query in about 2.6 us
/// on a 1000-point collar template (it converts every query point and goes
/// through FLANN's generic matrices); nanoflann takes about 0.1 us, and ICP
/// and the overlap make tens of thousands of queries per camera frame.
class NearestNeighbours {
 public:
  struct Hit {
    int index = -1;          ///< into the points given; -1 when the set is empty
    float distance2 = 0.0f;  ///< squared distance [m^2]
  };

  explicit NearestNeighbours(std::vector<Eigen::Vector3f> points);
  ~NearestNeighbours();
  NearestNeighbours(const NearestNeighbours&) = delete;
  NearestNeighbours& operator=(const NearestNeighbours&) = delete;

  Hit nearest(const Eigen::Vector3f& query) const;
  /// The k nearest (fewer when the set is smaller), closest first; `out` is
  /// overwritten.
  void nearest_k(const Eigen::Vector3f& query, std::size_t k, std::vector<Hit>& out) const;
  std::size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace we::perception
