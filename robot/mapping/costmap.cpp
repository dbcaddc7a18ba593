#include "robot/mapping/costmap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::mapping {

namespace {

constexpr int kShift = 8;  // fillPoly sub-pixel bits
constexpr int kLutStepsPerCell = 16;

std::string join(const std::vector<std::string>& errors) {
  return common::join_errors("costmap", errors);
}

}  // namespace

std::vector<std::string> CostmapParams::validate(const Footprint& footprint) const {
  std::vector<std::string> errors;
  constexpr auto fmt = common::format_value;
  if (!(resolution_m >= 0.005 && resolution_m <= 1.0)) {
    errors.push_back("resolution_m: must be within [0.005, 1] m (got " + fmt(resolution_m) + ")");
  }
  if (!(padding_m >= 0.0 && padding_m <= 100.0))
    errors.push_back("padding_m: must be within [0, 100] m (got " + fmt(padding_m) + ")");
  if (!(cost_scaling_factor > 0.0 && cost_scaling_factor < 100.0)) {
    errors.push_back("cost_scaling_factor: must be within (0, 100) (got " +
                     fmt(cost_scaling_factor) + ")");
  }
  if (!(collar_radius_m >= 0.0 && collar_radius_m < 1.0)) {
    errors.push_back("collar_radius_m: must be within [0, 1) m (got " + fmt(collar_radius_m) + ")");
  }
  if (!(inflation_radius_m >= footprint.circumscribed_radius() && inflation_radius_m < 20.0)) {
    errors.push_back("inflation_radius_m: must cover the footprint's circumscribed radius " +
                     fmt(footprint.circumscribed_radius()) + " m (got " + fmt(inflation_radius_m) +
                     ")");
  }
  if (!(max_side_m >= 1.0 && max_side_m <= 2000.0))
    errors.push_back("max_side_m: must be within [1, 2000] m (got " + fmt(max_side_m) + ")");
  for (const auto& e : footprint.validate()) errors.push_back("footprint." + e);
  return errors;
}

Costmap::Costmap(double origin_x_m, double origin_y_m, int width_cells, int height_cells,
                 const CostmapParams& params, const Footprint& footprint)
    : origin_x_(origin_x_m),
      origin_y_(origin_y_m),
      width_(width_cells),
      height_(height_cells),
      params_(params),
      footprint_(footprint) {
  auto errors = params.validate(footprint);
  if (width_cells < 1 || height_cells < 1 ||
      static_cast<long long>(width_cells) * height_cells > 100'000'000LL) {
    errors.push_back("size: must be 1..1e8 cells (got " + std::to_string(width_cells) + " x " +
                     std::to_string(height_cells) + ")");
  }
  if (!errors.empty()) throw std::invalid_argument(join(errors));
  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  static_lethal_.assign(n, 0);
  obstacle_lethal_.assign(n, 0);
  lethal_.assign(n, 0);
  costs_.assign(n, kFreeCost);
  distance_cells_.assign(n, std::numeric_limits<float>::max());
  components_.assign(n, 0);
  // Distances are between cell centres; half a cell diagonal more keeps the
  // skip rule conservative for the corners of both cells.
  possibly_inscribed_ = cost_at_distance(footprint_.circumscribed_radius() +
                                         0.5 * std::sqrt(2.0) * params.resolution_m);
}

namespace {
// The map's extent: what the operator maps plus padding and a collar [m].
std::array<double, 4> padded_extent(const site::Site& site, const CostmapParams& params) {
  auto [min_x, min_y, max_x, max_y] = site::extent(site);
  const double pad = params.padding_m + params.collar_radius_m;
  return {min_x - pad, min_y - pad, max_x + pad, max_y + pad};
}
}  // namespace

std::string Costmap::size_refusal(const site::Site& site, const CostmapParams& params) {
  const auto [min_x, min_y, max_x, max_y] = padded_extent(site, params);
  if (max_x - min_x <= params.max_side_m && max_y - min_y <= params.max_side_m) return "";
  return "the site's map would be " + common::format_value(max_x - min_x) + " m x " +
         common::format_value(max_y - min_y) + " m, beyond costmap.max_side_m " +
         common::format_value(params.max_side_m) + " m (a ring or zone far from the others?)";
}

Costmap Costmap::from_site(const site::Site& site, const CostmapParams& params,
                           const Footprint& footprint) {
  if (auto why = size_refusal(site, params); !why.empty())
    throw std::invalid_argument("costmap of site '" + site.name + "': " + why);
  const auto [min_x, min_y, max_x, max_y] = padded_extent(site, params);
  const int w = static_cast<int>(std::ceil((max_x - min_x) / params.resolution_m));
  const int h = static_cast<int>(std::ceil((max_y - min_y) / params.resolution_m));
  Costmap map(min_x, min_y, w, h, params, footprint);
  for (const auto& z : site.no_go_zones) {
    if (z.kind == site::NoGoKind::kBoundary) {
      map.add_keep_inside(z.polygon);
    } else {
      map.add_no_go(z.polygon);
    }
  }
  for (const auto& r : site.rings) map.add_no_go_disc(r.p_map, params.collar_radius_m);
  map.update();
  return map;
}

bool Costmap::world_to_cell(double x, double y, int& cx, int& cy) const {
  const double fx = (x - origin_x_) / params_.resolution_m;
  const double fy = (y - origin_y_) / params_.resolution_m;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_)) return false;
  cx = static_cast<int>(fx);
  cy = static_cast<int>(fy);
  return true;
}

geometry::Vec2 Costmap::cell_center(int cx, int cy) const {
  return {origin_x_ + (cx + 0.5) * params_.resolution_m,
          origin_y_ + (cy + 0.5) * params_.resolution_m};
}

namespace {
// Rows are cy, columns cx; pixel centres sit at integer coordinates.
void fill_polygon(std::vector<std::uint8_t>& layer, int w, int h, double ox, double oy, double res,
                  const geometry::Polygon& poly) {
  if (poly.size() < 3) return;
  cv::Mat img(h, w, CV_8U, layer.data());
  std::vector<cv::Point> pts;
  pts.reserve(poly.size());
  for (const auto& v : poly) {
    pts.emplace_back(static_cast<int>(std::lround(((v.x() - ox) / res - 0.5) * (1 << kShift))),
                     static_cast<int>(std::lround(((v.y() - oy) / res - 0.5) * (1 << kShift))));
  }
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(1), cv::LINE_8, kShift);
}

void fill_disc(std::vector<std::uint8_t>& layer, int w, int h, double ox, double oy, double res,
               const geometry::Vec2& c, double r) {
  const int x0 = std::max(0, static_cast<int>(std::floor((c.x() - r - ox) / res)));
  const int x1 = std::min(w - 1, static_cast<int>(std::floor((c.x() + r - ox) / res)));
  const int y0 = std::max(0, static_cast<int>(std::floor((c.y() - r - oy) / res)));
  const int y1 = std::min(h - 1, static_cast<int>(std::floor((c.y() + r - oy) / res)));
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      const double dx = ox + (cx + 0.5) * res - c.x();
      const double dy = oy + (cy + 0.5) * res - c.y();
      if (dx * dx + dy * dy <= r * r) layer[static_cast<std::size_t>(cy) * w + cx] = 1;
    }
  }
}
}  // namespace

void Costmap::add_no_go(const geometry::Polygon& polygon_map) {
  fill_polygon(static_lethal_, width_, height_, origin_x_, origin_y_, params_.resolution_m,
               polygon_map);
}

void Costmap::add_keep_inside(const geometry::Polygon& polygon_map) {
  std::vector<std::uint8_t> inside(static_lethal_.size(), 0);
  fill_polygon(inside, width_, height_, origin_x_, origin_y_, params_.resolution_m, polygon_map);
  for (std::size_t i = 0; i < inside.size(); ++i) {
    if (!inside[i]) static_lethal_[i] = 1;
  }
}

void Costmap::add_no_go_disc(const geometry::Vec2& center_map, double radius_m) {
  fill_disc(static_lethal_, width_, height_, origin_x_, origin_y_, params_.resolution_m, center_map,
            radius_m);
}

void Costmap::add_obstacle_disc(const geometry::Vec2& center_map, double radius_m) {
  fill_disc(obstacle_lethal_, width_, height_, origin_x_, origin_y_, params_.resolution_m,
            center_map, radius_m);
}

void Costmap::clear_obstacles() { std::fill(obstacle_lethal_.begin(), obstacle_lethal_.end(), 0); }

std::uint8_t Costmap::cost_at_distance(double d) const {
  if (d <= 0.0) return kLethalCost;
  const double r_in = footprint_.inscribed_radius();
  if (d <= r_in) return kInscribedCost;
  if (d > params_.inflation_radius_m) return kFreeCost;
  return static_cast<std::uint8_t>(
      std::floor(kMaxNonObstacleCost * std::exp(-params_.cost_scaling_factor * (d - r_in))));
}

double Costmap::distance_to_lethal(int cx, int cy) const {
  return static_cast<double>(distance_cells_[index(cx, cy)]) * params_.resolution_m;
}

void Costmap::update() {
  for (std::size_t i = 0; i < lethal_.size(); ++i)
    lethal_[i] = static_lethal_[i] | obstacle_lethal_[i];
  inflate();
  cv::Mat free_mask(height_, width_, CV_8U);
  for (std::size_t i = 0; i < costs_.size(); ++i)
    free_mask.data[i] = costs_[i] < kInscribedCost ? 1 : 0;
  cv::Mat labels(height_, width_, CV_32S, components_.data());
  cv::connectedComponents(free_mask, labels, 8, CV_32S);
  for (std::size_t i = 0; i < components_.size(); ++i) {
    if (free_mask.data[i] == 0) components_[i] = -1;
  }
}

void Costmap::inflate() {
  // Felzenszwalb-Huttenlocher exact Euclidean distance transform (OpenCV's
  // DIST_MASK_PRECISE), then a lookup table from distance to cost: the same
  // scheme as Nav2's inflation layer, without per-cell loops over a radius.
  const std::size_t n = lethal_.size();
  bool any_lethal = false;
  cv::Mat src(height_, width_, CV_8U);
  for (std::size_t i = 0; i < n; ++i) {
    src.data[i] = lethal_[i] ? 0 : 255;
    any_lethal = any_lethal || lethal_[i];
  }
  if (!any_lethal) {
    std::fill(distance_cells_.begin(), distance_cells_.end(), std::numeric_limits<float>::max());
    std::fill(costs_.begin(), costs_.end(), kFreeCost);
    return;
  }
  cv::Mat dist(height_, width_, CV_32F, distance_cells_.data());
  cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);

  const double res = params_.resolution_m;
  const int lut_size =
      static_cast<int>(std::ceil(params_.inflation_radius_m / res * kLutStepsPerCell)) + 2;
  std::vector<std::uint8_t> lut(static_cast<std::size_t>(lut_size));
  for (int i = 0; i < lut_size; ++i)
    lut[static_cast<std::size_t>(i)] = cost_at_distance(i * res / kLutStepsPerCell);
  const float limit = static_cast<float>(lut_size - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const float d = distance_cells_[i] * kLutStepsPerCell;
    costs_[i] = d >= limit ? kFreeCost : lut[static_cast<std::size_t>(d)];
  }
}

}  // namespace we::mapping
