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

TEST(RingPose, FindsTheRingAtTheStagingPoseAndRecoversItsPose) {
  const RingPoseEstimator est;
  // Staging: the chamber 0.45 m short of the ring, facing it.
  const auto shot = shoot({-1.05, 0.0, 0.0}, sim::CameraNoiseParams::none(), 0.0, 1);
  const auto r = est.estimate(shot.frame, RegistrationMethod::kGlobalIcp, shot.up_camera);
  ASSERT_TRUE(r.detected) << r.message;
  EXPECT_TRUE(r.registered) << r.message;
  const double pos = (r.T_camera_ring.translation() - shot.T_camera_ring.translation()).norm();
  const double axis = axis_error_deg(r.T_camera_ring, shot.T_camera_ring);
  std::printf("clean: %.2f mm, %.2f deg, overlap %.2f, %zu points, %.1f ms %s\n", pos * 1e3,
              axis, r.overlap, r.points, r.time_ms, r.message.c_str());
  EXPECT_LT(pos, 0.001);
  EXPECT_LT(axis, 1.0);
}

sim::CameraNoiseParams daylight() {
  sim::CameraNoiseParams n;
  n.depth_noise_per_m2 = 0.006;
  n.hole_fraction = 0.02;
  n.edge_hole_fraction = 0.4;
  n.sun_variation = 0.35;
  n.rgb_noise = 3.0;
  return n;
}

// Outdoor noise, bumps, the sun and the chamber's rim over part of the
// collar: the shaded walls are grown from the sunlit rim, and registration
// meets the outdoor target.
TEST(RingPose, APartlyOccludedRingInDaylightIsRegistered) {
  const RingPoseEstimator est;
  const auto shot = shoot({-1.08, 0.04, 0.05}, daylight(), 0.10, 2);
  const auto r = est.estimate(shot.frame, RegistrationMethod::kGlobalIcp, shot.up_camera);
  ASSERT_TRUE(r.detected) << r.message;
  const double pos = (r.T_camera_ring.translation() - shot.T_camera_ring.translation()).norm();
  const double axis = axis_error_deg(r.T_camera_ring, shot.T_camera_ring);
  std::printf("outdoor: %.2f mm, %.2f deg, overlap %.2f, %zu points, %.1f ms\n", pos * 1e3, axis,
              r.overlap, r.points, r.time_ms);
  EXPECT_TRUE(r.registered) << r.message;
  EXPECT_FALSE(r.used_fallback);
  EXPECT_GE(r.overlap, 0.2);
  EXPECT_LT(pos, 0.005);
  EXPECT_LT(axis, 2.5);
}

// When registration cannot reach the overlap threshold (here: a threshold
// no partial view can reach), the pipeline says so and hands back its
// centroid guess, flagged.
TEST(RingPose, FailedRegistrationFallsBackToTheFlaggedCentroidGuess) {
  RingPoseParams p;
  p.min_overlap = 0.99;
  const RingPoseEstimator est(p);
  const auto shot = shoot({-1.05, 0.0, 0.0}, daylight(), 0.10, 3);
  const auto r = est.estimate(shot.frame, RegistrationMethod::kGlobalIcp, shot.up_camera);
  ASSERT_TRUE(r.detected) << r.message;
  EXPECT_FALSE(r.registered);
  EXPECT_TRUE(r.used_fallback);
  EXPECT_NE(r.message.find("centroid fallback"), std::string::npos) << r.message;
  // The rim circle fit: centimetres, not millimetres, but on the collar.
  const double pos = (r.T_camera_ring.translation() - shot.T_camera_ring.translation()).norm();
  std::printf("fallback: %.1f mm from the truth (%s)\n", pos * 1e3, r.message.c_str());
  EXPECT_LT(pos, 0.03);
  EXPECT_LT(axis_error_deg(r.T_camera_ring, shot.T_camera_ring), 5.0);
}

// The chamber's sunlit side touches the collar in the image when the robot
// is turned; the detector keeps them apart by the step in depth and finds
// the collar where the truth projects it.
TEST(RingDetector, KeepsTheCollarApartFromTheChamberInFrontOfIt) {
  const ClassicalRingDetector det;
  for (const double yaw : {0.49, -0.49}) {
    const auto shot = shoot({-1.05, 0.0, yaw}, daylight(), 0.10, 4);
    const auto d = det.detect(shot.frame);
    ASSERT_TRUE(d) << "yaw " << yaw;
    // The rim's centre, projected through the intrinsics.
    const geometry::Vec3 c =
        shot.T_camera_ring * geometry::Vec3(0.0, 0.0, 0.05);
    const auto& K = shot.frame.intrinsics;
    const double u = K.fx * c.x() / c.z() + K.cx, v = K.fy * c.y() / c.z() + K.cy;
    EXPECT_NEAR(d->ellipse_cx, u, 12.0) << "yaw " << yaw;
    EXPECT_NEAR(d->ellipse_cy, v, 12.0) << "yaw " << yaw;
    EXPECT_LT(d->width, 200) << "a collar, not the chamber: yaw " << yaw;
    EXPECT_GE(d->confidence, 0.35);
  }
}

TEST(RingPose, NoRingInViewIsReportedNotInvented) {
  const RingPoseEstimator est;
  // Facing away from the ring.
  const auto shot = shoot({-1.05, 0.0, 3.14159}, sim::CameraNoiseParams::none(), 0.0, 1);
  const auto r = est.estimate(shot.frame, RegistrationMethod::kGlobalIcp, shot.up_camera);
  EXPECT_FALSE(r.detected);
  EXPECT_FALSE(r.message.empty());
}

}  // namespace
}  // namespace we::perception
