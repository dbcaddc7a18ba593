#include "robot/perception/nearest_neighbours.hpp"

#include <cstdint>
#include <nanoflann.hpp>

namespace we::perception {

struct NearestNeighbours::Impl {
  // nanoflann's dataset adaptor interface.
  struct Points {
    std::vector<Eigen::Vector3f> p;
    std::size_t kdtree_get_point_count() const { return p.size(); }
    float kdtree_get_pt(std::size_t i, std::size_t d) const { return p[i][static_cast<int>(d)]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
      return false;  // nanoflann computes it
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Points>,
                                                   Points, 3, std::uint32_t>;
  Points points;
  std::unique_ptr<Tree> tree;
};

NearestNeighbours::NearestNeighbours(std::vector<Eigen::Vector3f> points)
    : impl_(std::make_unique<Impl>()) {
  impl_->points.p = std::move(points);
  if (!impl_->points.p.empty())
    impl_->tree = std::make_unique<Impl::Tree>(3, impl_->points,
                                               nanoflann::KDTreeSingleIndexAdaptorParams(10));
}

NearestNeighbours::~NearestNeighbours() = default;

NearestNeighbours::Hit NearestNeighbours::nearest(const Eigen::Vector3f& query) const {
  Hit h;
  if (!impl_->tree) return h;
  std::uint32_t index = 0;
  float d2 = 0.0f;
  if (impl_->tree->knnSearch(query.data(), 1, &index, &d2) == 1) {
    h.index = static_cast<int>(index);
    h.distance2 = d2;
  }
  return h;
}

void NearestNeighbours::nearest_k(const Eigen::Vector3f& query, std::size_t k,
                                  std::vector<Hit>& out) const {
  out.clear();
  if (!impl_->tree || k == 0) return;
  thread_local std::vector<std::uint32_t> index;
  thread_local std::vector<float> d2;
  index.resize(k);
  d2.resize(k);
  const std::size_t n = impl_->tree->knnSearch(query.data(), k, index.data(), d2.data());
  for (std::size_t i = 0; i < n; ++i) out.push_back({static_cast<int>(index[i]), d2[i]});
}

std::size_t NearestNeighbours::size() const { return impl_->points.p.size(); }

}  // namespace we::perception
