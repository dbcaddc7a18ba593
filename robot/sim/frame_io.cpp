#include "robot/sim/frame_io.hpp"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace we::sim {

std::string write_rgbd_png(const hal::RgbdFrame& frame, const std::filesystem::path& dir,
                           const std::string& stem) {
  const int w = frame.intrinsics.width, h = frame.intrinsics.height;
  const auto pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (frame.rgb.size() != 3 * pixels || frame.depth_m.size() != pixels)
    return "frame buffers do not match its " + std::to_string(w) + " x " + std::to_string(h) +
           " intrinsics";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "cannot create " + dir.string() + ": " + ec.message();
  cv::Mat rgb(h, w, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::Mat depth(h, w, CV_16UC1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float d = frame.depth_m[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) +
                                    static_cast<std::size_t>(u)];
      depth.at<std::uint16_t>(v, u) =
          static_cast<std::uint16_t>(std::clamp(std::lround(d * 1000.0f), 0L, 65535L));
    }
  }
  const auto rgb_path = dir / (stem + "_rgb.png");
  const auto depth_path = dir / (stem + "_depth.png");
  if (!cv::imwrite(rgb_path.string(), bgr)) return "cannot write " + rgb_path.string();
  if (!cv::imwrite(depth_path.string(), depth)) return "cannot write " + depth_path.string();
  return {};
}

}  // namespace we::sim
