// The ring pose pipeline on frames the twin renders, against its ground truth.
#include "robot/perception/ring_pose_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "robot/geometry/angles.hpp"
#include "robot/sim/twin.hpp"

namespace we::perception {
namespace {

const geometry::Isometry3 kTBaseCamera =
    geometry::make_isometry({0.45, 0.0, 0.55}, {-2.4435, 0.0, -1.5708});  // config: camera_target

site::Site one_ring() {
  site::Site s;
  s.name = "t";
  s.datum = {56.2295, 9.5810, 62.0};
  s.rings.push_back({"R1", {0.0, 0.0}, 0.05, 0.20});
  return s;
}

struct Shot {
  hal::RgbdFrame frame;
  geometry::Isometry3 T_camera_ring;  // ground truth
  geometry::Vec3 up_camera;           // what the IMU's attitude and the mount give the robot
};

Shot shoot(const geometry::Pose2& base, const sim::CameraNoiseParams& noise, double bumps,
           std::uint64_t seed) {
  sim::TwinParams p;
  p.seed = seed;
  p.terrain.bump_amplitude_m = bumps;
  p.camera_noise = noise;
  p.cameras.push_back({"target", "camera_target", {}, kTBaseCamera});
  const auto site = one_ring();
  sim::Twin twin(p, {}, base, site);
  Shot s;
  s.frame = *twin.cameras()[0]->capture();
  const auto& ring = site.rings[0];
  const geometry::Isometry3 T_map_ring = geometry::make_isometry(
      {ring.p_map.x(), ring.p_map.y(), twin.terrain().height(ring.p_map.x(), ring.p_map.y())},
      {ring.tilt_rad, 0.0, 0.0});
  const geometry::Isometry3 T_map_camera = twin.ground_truth().T_map_base_3d() * kTBaseCamera;
  s.T_camera_ring = T_map_camera.inverse() * T_map_ring;
  s.up_camera = T_map_camera.linear().transpose() * geometry::Vec3::UnitZ();
  return s;
}

double axis_error_deg(const geometry::Isometry3& a, const geometry::Isometry3& b) {
  const double c = std::clamp(a.linear().col(2).dot(b.linear().col(2)), -1.0, 1.0);
  return geometry::rad_to_deg(std::acos(c));
}

sim::CameraNoiseParams clean() {
  sim::CameraNoiseParams n;
  n.depth_noise_per_m2 = 0.0;
  n.hole_fraction = 0.0;
  n.edge_hole_fraction = 0.0;
  n.rgb_noise = 0.0;
  n.sun_variation = 0.0;
  return n;
}

TEST(RingPose, FindsTheRingAtTheStagingPoseAndRecoversItsPose) {
  const RingPoseEstimator est;
  // Staging: the chamber 0.45 m short of the ring, facing it.
  const auto shot = shoot({-1.05, 0.0, 0.0}, clean(), 0.0, 1);
  const auto r = est.estimate(shot.frame, RegistrationMethod::kGlobalIcp, shot.up_camera);
  ASSERT_TRUE(r.detected) << r.message;
  EXPECT_TRUE(r.registered) << r.message;
  const double pos = (r.T_camera_ring.translation() - shot.T_camera_ring.translation()).norm();
  const double axis = axis_error_deg(r.T_camera_ring, shot.T_camera_ring);
  std::printf("clean: %.2f mm, %.2f deg, overlap %.2f, %zu points, %.1f ms %s\n", pos * 1e3,
              axis, r.overlap, r.points, r.time_ms, r.message.c_str());
  EXPECT_LT(pos, 0.003);
  EXPECT_LT(axis, 1.0);
}

// Outdoor noise, bumps, the sun behind the collar and the chamber's rim over
// part of it: the detector finds only part of the collar, registration does
// not reach the overlap threshold, and the pipeline says so and hands back
// its centroid guess. (Outdoor registration quality is issue 6's open work.)
TEST(RingPose, APartlyOccludedRingInDaylightGetsAFlaggedCentroidFallback) {
  const RingPoseEstimator est;
  sim::CameraNoiseParams n;  // defaults: the outdoor-like noise is in the profile
  n.depth_noise_per_m2 = 0.006;
  n.hole_fraction = 0.02;
  n.edge_hole_fraction = 0.4;
  n.sun_variation = 0.35;
  n.rgb_noise = 3.0;
  const auto shot = shoot({-1.08, 0.04, 0.05}, n, 0.10, 2);
  const auto r = est.estimate(shot.frame, RegistrationMethod::kGlobalIcp, shot.up_camera);
  ASSERT_TRUE(r.detected) << r.message;
  const double pos = (r.T_camera_ring.translation() - shot.T_camera_ring.translation()).norm();
  const double axis = axis_error_deg(r.T_camera_ring, shot.T_camera_ring);
  std::printf("outdoor: %.2f mm, %.2f deg, overlap %.2f, %zu points, %.1f ms, %s\n", pos * 1e3,
              axis, r.overlap, r.points, r.time_ms, r.registered ? "registered" : "fallback");
  EXPECT_TRUE(r.registered || r.used_fallback);
  if (r.used_fallback) {
    EXPECT_NE(r.message.find("centroid fallback"), std::string::npos);
  }
  EXPECT_LT(pos, 0.02);
  EXPECT_LT(axis, 5.0);
}

TEST(RingPose, NoRingInViewIsReportedNotInvented) {
  const RingPoseEstimator est;
  const auto shot = shoot({-1.05, 0.0, 3.14159}, clean(), 0.0, 1);  // facing away
  const auto r = est.estimate(shot.frame, RegistrationMethod::kGlobalIcp, shot.up_camera);
  EXPECT_FALSE(r.detected);
  EXPECT_FALSE(r.message.empty());
}

}  // namespace
}  // namespace we::perception
