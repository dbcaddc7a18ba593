#pragma once

#include <string>

#include "robot/hal/camera.hpp"
#include "robot/perception/depth_projection.hpp"
#include "robot/perception/registration.hpp"
#include "robot/perception/ring_detector.hpp"
#include "robot/perception/yolo_seg.hpp"
#include "robot/site/collar_model.hpp"

namespace we::perception {

struct RingPoseParams {
  RingDetectorParams detector;   ///< the classical detector
  YoloSegParams model;           ///< a segmentation model instead, when its path is set
  DepthProjectionParams projection;
  /// Features and the global step on a 1 cm grid (a few hundred points, so
  /// FPFH and SAC stay within the frame budget); ICP on 4 mm, against a
  /// template dense enough that the rounded rim's facets are all sampled.
  RegistrationParams registration = [] {
    RegistrationParams p;
    p.voxel_m = 0.012;
    p.icp_voxel_m = 0.004;
    p.normal_radius_m = 0.024;
    p.feature_radius_m = 0.035;
    p.max_correspondence_m = 0.012;
    p.icp_max_correspondence_m = 0.012;
    p.overlap_threshold_m = 0.005;
    p.sac_iterations = 600;
    p.sac_inlier_fraction = 0.2;
    return p;
  }();
  double min_overlap = 0.2;       ///< the paper's success threshold
  double template_points_per_cm2 = 8.0;
  site::CollarGeometry collar;    ///< the model both the twin and the template use

  std::vector<std::string> validate() const;
};

/// The paper's ring pose pipeline: mask -> masked depth -> points -> centroid
/// guess (plane normal and a circle fit of the rim) -> registration of the
/// template -> overlap. The collar is symmetric about its axis, so the
/// returned pose has a canonical yaw: its x axis is the camera's x projected
/// onto the collar plane.
struct RingPoseResult {
  bool detected = false;
  bool registered = false;    ///< registration converged with overlap >= min_overlap
  bool used_fallback = false; ///< the pose is the centroid guess (flagged)
  geometry::Isometry3 T_camera_ring = geometry::Isometry3::Identity();  ///< optical frame
  double overlap = 0.0;
  double time_ms = 0.0;       ///< the whole pipeline for this frame
  std::size_t points = 0;     ///< observed points after filtering
  std::string message;
};

class RingPoseEstimator {
 public:
  /// Throws std::invalid_argument for invalid params.
  explicit RingPoseEstimator(const RingPoseParams& params = {});
  /// `up_camera`: the gravity up direction in the camera's optical frame
  /// (camera mount and IMU attitude); the collar axis is close to it. Zero:
  /// unknown, the axis comes from the points alone.
  RingPoseResult estimate(const hal::RgbdFrame& frame, RegistrationMethod method,
                          const geometry::Vec3& up_camera = geometry::Vec3::Zero()) const;
  const PointCloud& template_cloud() const { return template_; }
  /// Which detector runs, and why the configured model did not load, if so.
  const std::string& detector_message() const { return detector_message_; }
  std::string_view detector_name() const { return detector_->name(); }

 private:
  RingPoseParams params_;
  std::string detector_message_;
  std::unique_ptr<RingDetector> detector_;
  PointCloud template_;
  RegistrationTarget target_;  ///< the template, prepared once
};

/// The pose with the canonical yaw (x = camera x projected on the collar plane).
geometry::Isometry3 canonical_ring_pose(const geometry::Isometry3& T_camera_ring);

}  // namespace we::perception
