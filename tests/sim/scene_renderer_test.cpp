// The twin's RGB-D renderer against geometry computed by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "robot/sim/scene_renderer.hpp"
#include "robot/sim/twin.hpp"
#include "tests/sim/twin_test_rig.hpp"

namespace we::sim {
namespace {

site::Site flat_site(bool with_ring) {
  site::Site s = test::bare_site();
  if (with_ring) s.rings.push_back({"R1", {0.0, 0.0}, 0.05, 0.20});
  return s;
}

// A camera `height_m` above (x, y), looking straight down; image x is map x,
// image y is map -y.
geometry::Isometry3 looking_down(double x, double y, double height_m) {
  geometry::Isometry3 T = geometry::Isometry3::Identity();
  geometry::Mat3 R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  T.linear() = R;
  T.translation() = geometry::Vec3(x, y, height_m);
  return T;
}

// A renderer over a flat site, default intrinsics, no chamber unless a test
// hangs one; `rng` drives the noise.
struct Scene {
  Scene(bool with_ring, std::uint64_t seed)
      : site(flat_site(with_ring)), terrain({}, site, 1), renderer(terrain, site), rng(seed) {
    dyn.chamber = false;
  }
  hal::RgbdFrame shot(const geometry::Isometry3& T_map_camera,
                      const CameraNoiseParams& noise = CameraNoiseParams::none()) {
    hal::RgbdFrame f;
    renderer.render(T_map_camera, K, dyn, noise, rng, f);
    return f;
  }
  site::Site site;
  Terrain terrain;
  SceneRenderer renderer;
  hal::CameraIntrinsics K;
  DynamicScene dyn;
  std::mt19937_64 rng;
};

float depth_at(const hal::RgbdFrame& f, int u, int v) {
  return f.depth_m[static_cast<std::size_t>(v) * static_cast<std::size_t>(f.intrinsics.width) +
                   static_cast<std::size_t>(u)];
}

TEST(SceneRenderer, DepthOfAFlatFloorIsItsDistanceEverywhere) {
  Scene scene(false, 1);
  const auto f = scene.shot(looking_down(0.3, -0.2, 1.0));
  ASSERT_EQ(f.depth_m.size(), 640u * 400u);
  for (float d : f.depth_m) ASSERT_NEAR(d, 1.0f, 1e-4f);
}

TEST(SceneRenderer, StereoNoiseGrowsWithRangeSquared) {
  Scene scene(false, 3);
  CameraNoiseParams noise = CameraNoiseParams::none();
  noise.depth_noise_per_m2 = 0.006;
  for (double h : {1.0, 2.0}) {
    const auto f = scene.shot(looking_down(0, 0, h), noise);
    double sum = 0, sum2 = 0;
    for (float d : f.depth_m) {
      sum += d - h;
      sum2 += (d - h) * (d - h);
    }
    const double n = static_cast<double>(f.depth_m.size());
    const double sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
    EXPECT_NEAR(sum / n, 0.0, 1e-4 * h * h);
    EXPECT_NEAR(sd, 0.006 * h * h, 0.05 * 0.006 * h * h) << "at " << h << " m";
  }
}

TEST(SceneRenderer, TheCollarRimIsWhereItsModelSaysAndTheGroundShowsInside) {
  Scene scene(true, 1);
  const auto f = scene.shot(looking_down(0, 0, 1.0));
  const auto& K = scene.K;
  // The rim top: radius 0.100 + 0.003 (mid-wall), 0.05 m up, so 0.95 m away:
  // u = cx + fx r / z.
  const double r = 0.103, z = 0.95;
  const int u = static_cast<int>(std::lround(K.cx + K.fx * r / z));
  EXPECT_NEAR(depth_at(f, u, 200), z, 0.002);
  EXPECT_NEAR(depth_at(f, 320, 200), 1.0, 1e-4);  // inside the collar: the ground
  EXPECT_NEAR(depth_at(f, 420, 200), 1.0, 1e-4);  // outside it
  // The white PVC is brighter than the grass.
  const auto px = [&](int uu, int vv) {
    return f.rgb[3 * (static_cast<std::size_t>(vv) * 640u + static_cast<std::size_t>(uu))];
  };
  EXPECT_GT(px(u, 200), px(420, 200) + 40);
}

TEST(SceneRenderer, TheChamberOccludesTheRingBelowIt) {
  Scene scene(true, 1);
  scene.dyn.chamber = true;
  scene.dyn.p_map_chamber_rim = geometry::Vec3(0.0, 0.0, 0.30);  // hanging 30 cm above the collar
  const auto f = scene.shot(looking_down(0, 0, 1.0));
  EXPECT_NEAR(depth_at(f, 320, 200), 1.0 - 0.55, 1e-3);  // the chamber's top at 0.55 m
}

TEST(SceneRenderer, TheSunChangesTheColoursButNotTheDepth) {
  Scene scene(true, 5);
  CameraNoiseParams noise = CameraNoiseParams::none();
  noise.sun_variation = 0.35;
  const auto a = scene.shot(looking_down(0, 0, 1.0), noise);
  const auto b = scene.shot(looking_down(0, 0, 1.0), noise);
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_NE(a.rgb, b.rgb);
}

TEST(TwinCameras, RenderOnlyWhenPolledAndSeeTheRingAheadOfTheChamber) {
  TwinParams p;
  hal::CameraIntrinsics K;
  p.cameras.push_back({"target", "camera_target", K,
                       geometry::make_isometry({0.45, 0.0, 0.55}, {-2.4435, 0.0, -1.5708})});
  auto site = flat_site(true);
  // The staging pose: the chamber (0.6 m ahead of base_link) 0.45 m short of the ring.
  Twin twin(p, {}, {-1.05, 0.0, 0.0}, site);
  ASSERT_EQ(twin.cameras().size(), 1u);
  auto frame = twin.cameras()[0]->capture();
  ASSERT_TRUE(frame.has_value());
  EXPECT_EQ(frame->frame_id, "camera_target");
  // Some pixels are the collar: nearer than the ground behind them. Count the
  // bright (PVC) pixels.
  int bright = 0;
  for (std::size_t k = 0; k < frame->depth_m.size(); ++k) {
    if (frame->rgb[3 * k] > 150 && frame->rgb[3 * k + 2] > 150 && frame->depth_m[k] > 0) ++bright;
  }
  EXPECT_GT(bright, 200);
}

}  // namespace
}  // namespace we::sim
