#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robot/hal/camera.hpp"

namespace we::perception {

/// A detected collar in an image: its pixel mask (1 = collar), box and a
/// confidence in [0, 1].
struct RingDetection {
  std::vector<std::uint8_t> mask;  ///< width x height, row-major
  int x = 0, y = 0, width = 0, height = 0;  ///< bounding box [px]
  double confidence = 0.0;
  double ellipse_cx = 0.0, ellipse_cy = 0.0;  ///< rim ellipse centre [px]
};

/// The classical detector (the default): white PVC against grass and peat is
/// unsaturated, and its sunlit rim is bright. Brightness is taken relative to
/// the frame's median, so a cloud over the sun does not change the answer.
/// Pale pixels, cut wherever the depth steps, form regions; a region counts
/// when it holds a seed (a bright pale pixel, or a neutral grey one for a
/// collar in the robot's shadow), so the shaded walls join their sunlit rim
/// while the chamber in front of the collar, a step in depth away, stays
/// apart. Morphology closes the rim, and the region must look like a rim (an
/// ellipse of the collar's size at its depth, hollow at its centre and
/// filled by its outline rather than solid).
struct RingDetectorParams {
  double max_saturation = 0.25;   ///< HSV S of PVC [0, 1]
  double min_relative_value = 1.1;  ///< seed: V over the frame's median V ...
  double seed_max_saturation = 0.12;  ///< ... or a grey this neutral (HSV S) [0, 1]
  double grow_relative_value = 0.6;  ///< grown (shaded wall): V over the median V
  double grow_depth_step_m = 0.02;   ///< largest depth step between grown neighbours [m] ...
  double grow_depth_step_per_m = 0.03;  ///< ... plus this per metre of depth [m/m]
  double rim_diameter_m = 0.212;  ///< the collar's outer diameter [m]; RingPoseEstimator sets it from its collar model
  double diameter_tolerance = 0.5;  ///< relative; the ellipse's size from its depth
  int min_area_px = 150;          ///< smaller blobs are noise
  double min_confidence = 0.35;

  std::vector<std::string> validate() const;
};

/// Finds the collar in a frame: the classical detector or a segmentation
/// model, behind one interface.
class RingDetector {
 public:
  virtual ~RingDetector() = default;
  /// The best collar in the frame, or nothing.
  virtual std::optional<RingDetection> detect(const hal::RgbdFrame& frame) const = 0;
  virtual std::string_view name() const = 0;
};

class ClassicalRingDetector : public RingDetector {
 public:
  /// Throws std::invalid_argument for invalid params.
  explicit ClassicalRingDetector(const RingDetectorParams& params = {});
  std::optional<RingDetection> detect(const hal::RgbdFrame& frame) const override;
  std::string_view name() const override { return "classical"; }

 private:
  RingDetectorParams params_;
};

}  // namespace we::perception
