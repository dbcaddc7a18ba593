#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "robot/time/clock.hpp"

namespace we::hal {

/// Pinhole intrinsics of an RGB-D camera whose colour and depth images are
/// registered (the Orbbec Gemini 335L's aligned depth): pixels [px], optical
/// frame x right, y down, z forward.
struct CameraIntrinsics {
  int width = 640;
  int height = 400;
  double fx = 320.0;  ///< 90 deg horizontal field of view at 640 px
  double fy = 320.0;
  double cx = 319.5;
  double cy = 199.5;
  double min_range_m = 0.15;  ///< closer than this the sensor reports no depth [m]
  double max_range_m = 6.0;   ///< farther than this likewise [m]

  std::vector<std::string> validate() const {
    std::vector<std::string> errors;
    if (width < 16 || height < 16 || width > 4096 || height > 4096)
      errors.push_back("width, height: must be within [16, 4096] px (got " +
                       std::to_string(width) + " x " + std::to_string(height) + ")");
    if (!(fx > 0.0 && fy > 0.0)) errors.push_back("fx, fy: must be positive");
    if (!(cx >= 0.0 && cx < width && cy >= 0.0 && cy < height))
      errors.push_back("cx, cy: the principal point must lie in the image");
    if (!(min_range_m > 0.0 && max_range_m > min_range_m))
      errors.push_back("min_range_m, max_range_m: need 0 < min < max");
    return errors;
  }
};

/// One registered colour + depth frame. `rgb` is row-major, 3 bytes per pixel
/// (R, G, B); `depth_m` is row-major in metres along the optical axis (z),
/// 0 where the sensor has no depth (out of range, holes, sky).
struct RgbdFrame {
  time::Time stamp{0};
  std::string frame_id;  ///< the optical frame, e.g. camera_target
  CameraIntrinsics intrinsics;
  std::vector<std::uint8_t> rgb;
  std::vector<float> depth_m;
};

class RgbdCamera {
 public:
  virtual ~RgbdCamera() = default;
  /// Name from the config ("target", "terrain").
  virtual const std::string& name() const = 0;
  virtual const CameraIntrinsics& intrinsics() const = 0;
  /// The latest frame; empty when the camera has none.
  virtual std::optional<RgbdFrame> capture() = 0;
};

}  // namespace we::hal
