// Masked depth to points, the outlier filter, and the k-d tree under ICP.
#include "robot/perception/depth_projection.hpp"

#include <gtest/gtest.h>

#include <random>

#include "robot/perception/nearest_neighbours.hpp"

namespace we::perception {
namespace {

// A tilted plane z = 1 + 0.2 x seen by a 64 x 40 pinhole camera.
hal::RgbdFrame plane_frame() {
  hal::RgbdFrame f;
  f.intrinsics.width = 64;
  f.intrinsics.height = 40;
  f.intrinsics.fx = f.intrinsics.fy = 50.0;
  f.intrinsics.cx = 31.5;
  f.intrinsics.cy = 19.5;
  f.rgb.assign(64 * 40 * 3, 0);
  f.depth_m.resize(64 * 40);
  for (int v = 0; v < 40; ++v)
    for (int u = 0; u < 64; ++u) {
      // The ray (a, b, 1) meets z = 1 + 0.2 x at z = 1 / (1 - 0.2 a).
      const double a = (u - 31.5) / 50.0;
      f.depth_m[static_cast<std::size_t>(v * 64 + u)] = static_cast<float>(1.0 / (1.0 - 0.2 * a));
    }
  return f;
}

TEST(DepthProjection, AKnownPlaneComesBackOnThePlane) {
  DepthProjectionParams p;
  p.voxel_m = 0.0;
  p.outlier_sigma = 0.0;
  const auto cloud = project_depth(plane_frame(), {}, p);
  ASSERT_EQ(cloud.points.size(), 64u * 40u);
  for (const auto& q : cloud.points) EXPECT_NEAR(q.z(), 1.0 + 0.2 * q.x(), 1e-5);
  // The corners through the intrinsics: u = 0 is x = -31.5 / 50 z.
  EXPECT_NEAR(cloud.points.front().x(), -31.5 / 50.0 * cloud.points.front().z(), 1e-5);
  EXPECT_NEAR(cloud.points.front().y(), -19.5 / 50.0 * cloud.points.front().z(), 1e-5);
}

TEST(DepthProjection, TheMaskHolesAndAFlyingPixelAreLeftOut) {
  auto f = plane_frame();
  std::vector<std::uint8_t> mask(64 * 40, 0);
  for (int v = 10; v < 30; ++v)
    for (int u = 10; u < 50; ++u) mask[static_cast<std::size_t>(v * 64 + u)] = 1;
  f.depth_m[20 * 64 + 20] = 0.0f;  // a hole
  f.depth_m[15 * 64 + 30] = 0.6f;  // 40 cm in front of the plane
  DepthProjectionParams p;
  p.voxel_m = 0.0;
  const auto cloud = project_depth(f, mask, p);
  EXPECT_EQ(cloud.points.size(), 20u * 40u - 2u);
  for (const auto& q : cloud.points) EXPECT_NEAR(q.z(), 1.0 + 0.2 * q.x(), 1e-5);
  // A mask of the wrong size is no projection at all.
  EXPECT_TRUE(project_depth(f, std::vector<std::uint8_t>(10, 1), p).points.empty());
}

TEST(NearestNeighbours, AgreesWithBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.2f, 0.2f);
  std::vector<Eigen::Vector3f> pts(500);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  const NearestNeighbours tree(pts);
  std::vector<NearestNeighbours::Hit> hits;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3f q(u(rng), u(rng), u(rng));
    int best = 0;
    for (int j = 1; j < 500; ++j)
      if ((pts[j] - q).squaredNorm() < (pts[best] - q).squaredNorm()) best = j;
    const auto h = tree.nearest(q);
    EXPECT_EQ(h.index, best);
    EXPECT_NEAR(h.distance2, (pts[best] - q).squaredNorm(), 1e-9);
    tree.nearest_k(q, 5, hits);
    ASSERT_EQ(hits.size(), 5u);
    EXPECT_EQ(hits.front().index, best);
    for (std::size_t k = 1; k < hits.size(); ++k)
      EXPECT_GE(hits[k].distance2, hits[k - 1].distance2);
  }
  EXPECT_EQ(NearestNeighbours({}).nearest(Eigen::Vector3f::Zero()).index, -1);
}

}  // namespace
}  // namespace we::perception
