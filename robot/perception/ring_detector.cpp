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
  if (!(seed_max_saturation >= 0.0 && seed_max_saturation <= max_saturation))
    common::fail(e, "seed_max_saturation", "must be within [0, max_saturation]", seed_max_saturation);
  common::require_positive(e, "grow_relative_value", grow_relative_value);
  if (grow_relative_value > min_relative_value)
    common::fail(e, "grow_relative_value", "must not exceed min_relative_value",
                 grow_relative_value);
  common::require_positive(e, "grow_depth_step_m", grow_depth_step_m);
  common::require_non_negative(e, "grow_depth_step_per_m", grow_depth_step_per_m);
  common::require_positive(e, "rim_diameter_m", rim_diameter_m);
  if (!(diameter_tolerance > 0.0 && diameter_tolerance < 1.0))
    common::fail(e, "diameter_tolerance", "must be within (0, 1)", diameter_tolerance);
  common::require_positive(e, "min_area_px", min_area_px);
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
    common::fail(e, "min_confidence", "must be within [0, 1]", min_confidence);
  return e;
}

namespace {

// Pale regions that never cross a step in depth, so two that touch in the
// image (the collar and the chamber in front of it) stay apart. A pixel is
// pale with S <= s_max and V >= v_grow; pixels where the depth jumps to the
// right or below neighbour (both with depth, by more than step_m +
// step_per_m z) are cut out, and the connected components of what is left
// (OpenCV, 4-neighbours) are the regions. Only a region holding a seed (pale
// with V >= v_seed: the sunlit rim; or grey with S <= s_seed: a collar in the
// robot's shadow has no sunlit rim) counts; its shaded walls join it through
// the pale pixels. Pixels without depth are cut too: depth cameras lose
// pixels along exactly the edges that must separate regions.
struct Regions {
  cv::Mat label;  // CV_32S, 0: background
  std::vector<int> area;       // per label
  std::vector<cv::Rect> box;
  std::vector<bool> seeded;
};

Regions pale_regions(const cv::Mat& sat, const cv::Mat& val, const std::vector<float>& depth,
                     double v_seed, double s_seed, double v_grow, double s_max, double step_m,
                     double step_per_m) {
  const int w = sat.cols, h = sat.rows;
  cv::Mat low_sat, bright, pale;
  cv::threshold(sat, low_sat, s_max, 255, cv::THRESH_BINARY_INV);
  cv::threshold(val, bright, v_grow - 1.0, 255, cv::THRESH_BINARY);
  cv::bitwise_and(low_sat, bright, pale);
  if (depth.size() == static_cast<std::size_t>(w) * static_cast<std::size_t>(h)) {
    const auto f_step = static_cast<float>(step_m), f_per_m = static_cast<float>(step_per_m);
    for (int v = 0; v < h; ++v) {
      const float* z = &depth[static_cast<std::size_t>(v) * static_cast<std::size_t>(w)];
      const float* z_below = v + 1 < h ? z + w : nullptr;
      auto* row = pale.ptr<std::uint8_t>(v);
      for (int u = 0; u < w; ++u) {
        if (!row[u]) continue;
        if (!(z[u] > 0.0f)) {
          row[u] = 0;  // a hole could bridge a step: the renderer and stereo drop edge pixels
          continue;
        }
        const float limit = f_step + f_per_m * z[u];
        if ((u + 1 < w && z[u + 1] > 0.0f && std::abs(z[u + 1] - z[u]) > limit) ||
            (z_below && z_below[u] > 0.0f && std::abs(z_below[u] - z[u]) > limit))
          row[u] = 0;
      }
    }
  }
  Regions r;
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(pale, r.label, stats, centroids, 4, CV_32S);
  r.area.resize(static_cast<std::size_t>(n));
  r.box.resize(static_cast<std::size_t>(n));
  r.seeded.assign(static_cast<std::size_t>(n), false);
  for (int i = 1; i < n; ++i) {
    r.area[static_cast<std::size_t>(i)] = stats.at<int>(i, cv::CC_STAT_AREA);
    r.box[static_cast<std::size_t>(i)] =
        cv::Rect(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                 stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
  }
  const auto seed = static_cast<std::uint8_t>(std::min(255.0, std::ceil(v_seed)));
  const auto grey = static_cast<std::uint8_t>(std::max(0.0, std::floor(s_seed)));
  for (int v = 0; v < h; ++v) {
    const auto* value = val.ptr<std::uint8_t>(v);
    const auto* saturation = sat.ptr<std::uint8_t>(v);
    const int* lab = r.label.ptr<int>(v);
    for (int u = 0; u < w; ++u)
      if (lab[u] && (value[u] >= seed || saturation[u] <= grey))
        r.seeded[static_cast<std::size_t>(lab[u])] = true;
  }
  return r;
}

// How much a region looks like a collar rim, in [0, 1], with its outline
// ellipse: the convex hull of the region (a rim broken by a shaded patch
// traces its inside too, and the hull is the rim's outer ellipse either way)
// must be an ellipse, not too flat, and hollow: the ground shows through
// inside it. A solid pale blob (the chamber's side, a sunlit stone) is not a
// collar. `blob` is the region's mask inside its padded box.
double rim_confidence(const cv::Mat& blob, cv::RotatedRect& ellipse) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(blob.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<cv::Point> all;
  for (const auto& c : contours) all.insert(all.end(), c.begin(), c.end());
  if (all.size() < 5) return 0.0;
  std::vector<cv::Point> hull;
  cv::convexHull(all, hull);
  if (hull.size() < 5) return 0.0;
  const cv::RotatedRect e = cv::fitEllipse(hull);
  const double a = 0.5 * std::max(e.size.width, e.size.height);
  const double b = 0.5 * std::min(e.size.width, e.size.height);
  if (b < 3.0) return 0.0;
  // Mean distance of the hull's points from the ellipse, relative to its size.
  const double th = e.angle * M_PI / 180.0;
  const double ww = e.size.width * 0.5, hh = e.size.height * 0.5;
  double dev = 0.0;
  for (const auto& p : hull) {
    const double dx = p.x - e.center.x, dy = p.y - e.center.y;
    const double x = dx * std::cos(th) + dy * std::sin(th);
    const double y = -dx * std::sin(th) + dy * std::cos(th);
    dev += std::abs(std::sqrt((x * x) / (ww * ww) + (y * y) / (hh * hh)) - 1.0);
  }
  dev /= static_cast<double>(hull.size());
  const double shape = std::clamp(1.0 - 4.0 * dev, 0.0, 1.0);
  const double aspect = std::clamp(b / a / 0.3, 0.0, 1.0);  // a collar is seen at >= ~17 deg
  cv::Mat filled = cv::Mat::zeros(blob.size(), CV_8UC1);
  cv::drawContours(filled, std::vector<std::vector<cv::Point>>{hull}, 0, 255, cv::FILLED);
  const double inside = cv::countNonZero(filled);
  cv::bitwise_and(filled, blob, filled);
  const double fill = inside > 0 ? cv::countNonZero(filled) / inside : 1.0;
  const double hollow = std::clamp((1.0 - fill) / 0.25, 0.0, 1.0);
  // And hollow where it matters: the ground shows at the rim's centre. The
  // hull of a solid face (the chamber's sunlit side over the ground) is
  // hollow beside the face, not at its middle.
  const cv::Rect centre = cv::Rect(cv::Point(static_cast<int>(e.center.x) - 2,
                                             static_cast<int>(e.center.y) - 2),
                                   cv::Size(5, 5)) &
                          cv::Rect(0, 0, blob.cols, blob.rows);
  if (centre.area() > 0 && cv::countNonZero(blob(centre)) * 2 > centre.area()) return 0.0;
  ellipse = e;
  return shape * aspect * hollow;
}

// Median depth [m] of a region's pixels that have one; 0 without any.
double median_depth(const Regions& r, int id, const std::vector<float>& depth, int w) {
  if (depth.size() != r.label.total()) return 0.0;
  std::vector<float> z;
  const cv::Rect& box = r.box[static_cast<std::size_t>(id)];
  for (int v = box.y; v < box.y + box.height; ++v) {
    const int* lab = r.label.ptr<int>(v);
    for (int u = box.x; u < box.x + box.width; ++u) {
      const float d = depth[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) +
                            static_cast<std::size_t>(u)];
      if (lab[u] == id && d > 0.0f) z.push_back(d);
    }
  }
  if (z.empty()) return 0.0;
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

}  // namespace

ClassicalRingDetector::ClassicalRingDetector(const RingDetectorParams& params) : params_(params) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("ring detector", errors));
}

std::optional<RingDetection> ClassicalRingDetector::detect(const hal::RgbdFrame& frame) const {
  const int w = frame.intrinsics.width, h = frame.intrinsics.height;
  if (w <= 0 || h <= 0 ||
      frame.rgb.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3)
    return std::nullopt;
  const cv::Mat rgb(h, w, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
  cv::Mat hsv;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
  std::vector<cv::Mat> ch;
  cv::split(hsv, ch);
  // The frame's median brightness (histogram), the reference for "bright".
  int hist[256] = {0};
  for (int k = 0; k < w * h; ++k) ++hist[ch[2].data[k]];
  int median = 0;
  for (int acc = 0; median < 255 && acc + hist[median] < w * h / 2; ++median) acc += hist[median];
  const double v_seed = std::min(250.0, std::max(40.0, params_.min_relative_value * median));
  const double v_grow = std::min(v_seed, std::max(20.0, params_.grow_relative_value * median));
  const Regions regions = pale_regions(
      ch[1], ch[2], frame.depth_m, v_seed, params_.seed_max_saturation * 255.0, v_grow,
      params_.max_saturation * 255.0, params_.grow_depth_step_m, params_.grow_depth_step_per_m);

  std::optional<RingDetection> best;
  const cv::Mat close_kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5});
  const cv::Rect image(0, 0, w, h);
  for (std::size_t id = 1; id < regions.area.size(); ++id) {
    if (!regions.seeded[id] || regions.area[id] < params_.min_area_px) continue;
    // The region in its box with a margin for the closing; morphology closes
    // the rim where noise broke it.
    const cv::Rect box = regions.box[id];
    const cv::Rect roi = (box + cv::Size(8, 8) - cv::Point(4, 4)) & image;
    cv::Mat blob(roi.size(), CV_8UC1);
    for (int v = 0; v < roi.height; ++v) {
      auto* row = blob.ptr<std::uint8_t>(v);
      const int* lab = regions.label.ptr<int>(roi.y + v) + roi.x;
      for (int u = 0; u < roi.width; ++u) row[u] = lab[u] == static_cast<int>(id) ? 255 : 0;
    }
    cv::morphologyEx(blob, blob, cv::MORPH_CLOSE, close_kernel);
    cv::RotatedRect e;
    const double confidence = rim_confidence(blob, e);
    if (confidence < params_.min_confidence) continue;
    // Its size: the major axis is the rim's diameter, unforeshortened, at the
    // region's median depth. Towards the image's border the projection
    // stretches it by up to ~25 %, hence a wide tolerance; the chamber's
    // rim, above the collar and nearer, is twice its size or more.
    const double z = median_depth(regions, static_cast<int>(id), frame.depth_m, w);
    if (z > 0.0) {
      const double diameter = std::max(e.size.width, e.size.height) * z / frame.intrinsics.fx;
      if (std::abs(diameter / params_.rim_diameter_m - 1.0) > params_.diameter_tolerance) continue;
    }
    if (best && best->confidence >= confidence) continue;
    RingDetection d;
    d.x = box.x;
    d.y = box.y;
    d.width = box.width;
    d.height = box.height;
    d.confidence = confidence;
    d.ellipse_cx = e.center.x + roi.x;
    d.ellipse_cy = e.center.y + roi.y;
    // The mask: the region's own pixels (rim and walls, not the ground inside).
    d.mask.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
    for (int v = box.y; v < box.y + box.height; ++v) {
      const int* lab = regions.label.ptr<int>(v);
      for (int u = box.x; u < box.x + box.width; ++u)
        d.mask[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) +
               static_cast<std::size_t>(u)] = lab[u] == static_cast<int>(id) ? 1 : 0;
    }
    best = std::move(d);
  }
  return best;
}

}  // namespace we::perception
