#pragma once

#include <cstdint>
#include <optional>
#include <string>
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
/// bright and unsaturated. Brightness is taken relative to the frame's median,
/// so a cloud over the sun does not change the answer; morphology closes the
/// rim, and the largest blob must look like a rim (an ellipse, hollow, filled
/// by the contour's outline rather than solid).
struct RingDetectorParams {
  double max_saturation = 0.25;   ///< HSV S of PVC [0, 1]
  double min_relative_value = 1.1;  ///< V over the frame's median V
  int min_area_px = 150;          ///< smaller blobs are noise
  double min_confidence = 0.35;

  std::vector<std::string> validate() const;
};

class RingDetector {
 public:
  explicit RingDetector(const RingDetectorParams& params = {});
  std::optional<RingDetection> detect(const hal::RgbdFrame& frame) const;

 private:
  RingDetectorParams params_;
};

}  // namespace we::perception
