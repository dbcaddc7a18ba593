#include "robot/perception/ring_detector.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::perception {

std::vector<std::string> RingDetectorParams::validate() const {
  std::vector<std::string> e;
  if (!(max_saturation > 0.0 && max_saturation <= 1.0))
    common::fail(e, "max_saturation", "must be within (0, 1]", max_saturation);
  common::require_positive(e, "min_relative_value", min_relative_value);
  common::require_positive(e, "min_area_px", min_area_px);
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
    common::fail(e, "min_confidence", "must be within [0, 1]", min_confidence);
  return e;
}

RingDetector::RingDetector(const RingDetectorParams& params) : params_(params) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("ring detector", errors));
}

std::optional<RingDetection> RingDetector::detect(const hal::RgbdFrame& frame) const {
  const int w = frame.intrinsics.width, h = frame.intrinsics.height;
  if (frame.rgb.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3)
    return std::nullopt;
  const cv::Mat rgb(h, w, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
  cv::Mat hsv;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
  std::vector<cv::Mat> ch;
  cv::split(hsv, ch);
  // The frame's median brightness (histogram), the reference for "bright".
  int hist[256] = {0};
  for (int v = 0; v < h; ++v) {
    const auto* row = ch[2].ptr<std::uint8_t>(v);
    for (int u = 0; u < w; ++u) ++hist[row[u]];
  }
  int median = 0;
  for (int acc = 0; median < 255 && acc + hist[median] < w * h / 2; ++median) acc += hist[median];
  const double v_min = std::min(250.0, std::max(40.0, params_.min_relative_value * median));
  cv::Mat bright, pale, mask;
  cv::threshold(ch[2], bright, v_min, 255, cv::THRESH_BINARY);
  cv::threshold(ch[1], pale, params_.max_saturation * 255.0, 255, cv::THRESH_BINARY_INV);
  cv::bitwise_and(bright, pale, mask);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5});
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel);
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));

  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::optional<RingDetection> best;
  for (const auto& c : contours) {
    const double area = cv::contourArea(c);
    if (area < params_.min_area_px || c.size() < 5) continue;
    // The outline is the convex hull: a rim broken by a shaded patch traces
    // its inside too, and the hull is the rim's outer ellipse either way.
    std::vector<cv::Point> hull;
    cv::convexHull(c, hull);
    if (hull.size() < 5) continue;
    const cv::RotatedRect e = cv::fitEllipse(hull);
    const double ellipse_area = M_PI * 0.25 * e.size.width * e.size.height;
    if (ellipse_area <= 0.0) continue;
    // How well the outline is an ellipse: mean distance of contour points
    // from the fitted ellipse, relative to its size.
    const double a = 0.5 * std::max(e.size.width, e.size.height);
    const double b = 0.5 * std::min(e.size.width, e.size.height);
    if (b < 3.0) continue;
    const double th = e.angle * M_PI / 180.0;
    double dev = 0.0;
    for (const auto& p : hull) {
      const double dx = p.x - e.center.x, dy = p.y - e.center.y;
      const double x = dx * std::cos(th) + dy * std::sin(th);
      const double y = -dx * std::sin(th) + dy * std::cos(th);
      const double ww = e.size.width * 0.5, hh = e.size.height * 0.5;
      dev += std::abs(std::sqrt((x * x) / (ww * ww) + (y * y) / (hh * hh)) - 1.0);
    }
    dev /= static_cast<double>(hull.size());
    const double shape = std::clamp(1.0 - 4.0 * dev, 0.0, 1.0);
    const double aspect = std::clamp(b / a / 0.3, 0.0, 1.0);  // a collar is seen at >= ~17 deg
    // A collar is hollow: inside the outline the ground shows through. A
    // solid pale blob (the chamber's side, a sunlit stone) is not a collar.
    cv::Mat blob = cv::Mat::zeros(h, w, CV_8UC1);
    cv::drawContours(blob, std::vector<std::vector<cv::Point>>{hull}, 0, 255, cv::FILLED);
    const double filled = cv::countNonZero(blob);
    cv::bitwise_and(blob, mask, blob);
    const double fill = filled > 0 ? cv::countNonZero(blob) / filled : 1.0;
    const double hollow = std::clamp((1.0 - fill) / 0.25, 0.0, 1.0);
    const double confidence = shape * aspect * hollow;
    if (confidence < params_.min_confidence) continue;
    if (best && best->confidence >= confidence) continue;
    RingDetection d;
    const cv::Rect box = cv::boundingRect(c);
    d.x = box.x;
    d.y = box.y;
    d.width = box.width;
    d.height = box.height;
    d.confidence = confidence;
    d.ellipse_cx = e.center.x;
    d.ellipse_cy = e.center.y;
    // The mask: the pale pixels of this blob (rim and walls, not the ground
    // inside it).
    d.mask.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
    for (int v = 0; v < h; ++v) {
      const auto* row = blob.ptr<std::uint8_t>(v);
      for (int u = 0; u < w; ++u)
        d.mask[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u)] =
            row[u] ? 1 : 0;
    }
    best = std::move(d);
  }
  return best;
}

}  // namespace we::perception
