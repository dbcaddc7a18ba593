#include "robot/mapping/footprint_checker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "robot/geometry/angles.hpp"

namespace we::mapping {

namespace {

// Distance from a map point to the map's edge (negative outside) [m].
double edge_distance(const Costmap& map, double x, double y) {
  const double x1 = map.origin_x() + map.width() * map.resolution();
  const double y1 = map.origin_y() + map.height() * map.resolution();
  return std::min({x - map.origin_x(), x1 - x, y - map.origin_y(), y1 - y});
}

// A lower bound of the distance from a map point to every lethal cell
// centre and to the map's edge: the distance field holds it for the cell
// centre, less how far the point is from that centre. Negative off the map.
// (Inline arithmetic: this runs tens of times per search expansion.)
inline double point_bound(const Costmap& map, double x, double y) {
  const double res = map.resolution();
  const double fx = (x - map.origin_x()) / res;
  const double fy = (y - map.origin_y()) / res;
  const double w = map.width(), h = map.height();
  if (!(fx >= 0.0 && fy >= 0.0 && fx < w && fy < h)) return -1.0;
  const int cx = static_cast<int>(fx), cy = static_cast<int>(fy);
  const double ux = fx - cx - 0.5, uy = fy - cy - 0.5;  // from the cell centre [cells]
  const double d = map.distance_cells()[static_cast<std::size_t>(cy) * map.width() + cx];
  const double edge = std::min({fx, w - fx, fy, h - fy});
  return (std::min(d, edge) - std::sqrt(ux * ux + uy * uy)) * res;
}

}  // namespace

FootprintChecker::FootprintChecker(const Costmap& map, int angle_bins, double margin_m)
    : map_(map), bins_(angle_bins) {
  if (angle_bins < 1 || angle_bins > 3600) {
    throw std::invalid_argument("footprint checker: angle_bins must be within [1, 3600] (got " +
                                std::to_string(angle_bins) + ")");
  }
  if (!(margin_m >= -0.5 * map.resolution() && margin_m < 1.0)) {
    throw std::invalid_argument(
        "footprint checker: margin_m must be within [-half a cell, 1) m (got " +
        std::to_string(margin_m) + ")");
  }
  padding_m_ = 0.5 * map.resolution() + margin_m;
  circumscribed_m_ = map.footprint().circumscribed_radius();
  // The outline sampled at half a cell, for the clearance bound.
  const auto& fp = map.footprint();
  const double hl = 0.5 * fp.length_m;
  const double hw = 0.5 * fp.width_m;
  const double ox = fp.center_offset_x_m;
  const geometry::Vec2 corners[4] = {{ox + hl, hw}, {ox - hl, hw}, {ox - hl, -hw}, {ox + hl, -hw}};
  outline_spacing_m_ = 0.5 * map.resolution();
  for (int e = 0; e < 4; ++e) {
    const geometry::Vec2& a = corners[e];
    const geometry::Vec2& b = corners[(e + 1) % 4];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / outline_spacing_m_)));
    for (int k = 0; k < n; ++k) outline_.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
}

int FootprintChecker::bin_of(double yaw) const {
  double a = std::fmod(yaw, 2.0 * geometry::kPi);
  if (a < 0) a += 2.0 * geometry::kPi;
  return static_cast<int>(std::lround(a / (2.0 * geometry::kPi) * bins_)) % bins_;
}

double FootprintChecker::bin_yaw(int bin) const { return 2.0 * geometry::kPi * bin / bins_; }

bool FootprintChecker::collides(double x, double y, int bin) const {
  return collides(x, y, bin_yaw(bin));
}

bool FootprintChecker::collides(double x, double y, double yaw) const {
  int cx = 0;
  int cy = 0;
  if (!map_.world_to_cell(x, y, cx, cy)) return true;
  if (map_.cost(cx, cy) == kLethalCost) return true;  // well inside the footprint
  // Nothing lethal (and no map edge) within the reach of any heading.
  if (point_bound(map_, x, y) > circumscribed_m_ + padding_m_) return false;
  return collides_exact(x, y, yaw);
}

// Scanline over the grown rectangle: for each row of cell centres, the
// x-interval the (convex) rectangle covers, then the lethal test on exactly
// the cells whose centres fall inside it.
bool FootprintChecker::collides_exact(double x, double y, double yaw) const {
  const auto& fp = map_.footprint();
  const double hl = 0.5 * fp.length_m + padding_m_;
  const double hw = 0.5 * fp.width_m + padding_m_;
  const double ox = fp.center_offset_x_m;
  const double c = std::cos(yaw), s = std::sin(yaw);
  geometry::Vec2 v[4];
  const double lx[4] = {ox + hl, ox - hl, ox - hl, ox + hl};
  const double ly[4] = {hw, hw, -hw, -hw};
  double ymin = 1e300, ymax = -1e300;
  for (int k = 0; k < 4; ++k) {
    v[k] = {x + c * lx[k] - s * ly[k], y + s * lx[k] + c * ly[k]};
    ymin = std::min(ymin, v[k].y());
    ymax = std::max(ymax, v[k].y());
  }
  const double res = map_.resolution();
  const double ox0 = map_.origin_x(), oy0 = map_.origin_y();
  // Rows whose centre y lies within [ymin, ymax].
  const int row0 = static_cast<int>(std::ceil((ymin - oy0) / res - 0.5));
  const int row1 = static_cast<int>(std::floor((ymax - oy0) / res - 0.5));
  const int w = map_.width(), h = map_.height();
  const auto& costs = map_.costs();
  for (int row = row0; row <= row1; ++row) {
    const double yc = oy0 + (row + 0.5) * res;
    double xmin = 1e300, xmax = -1e300;
    for (int k = 0; k < 4; ++k) {
      const auto& a = v[k];
      const auto& b = v[(k + 1) % 4];
      if ((a.y() - yc) * (b.y() - yc) > 0.0) continue;  // the edge does not cross this row
      if (a.y() == b.y()) {
        xmin = std::min({xmin, a.x(), b.x()});
        xmax = std::max({xmax, a.x(), b.x()});
      } else {
        const double xi = a.x() + (yc - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
        xmin = std::min(xmin, xi);
        xmax = std::max(xmax, xi);
      }
    }
    if (xmin > xmax) continue;
    const int col0 = static_cast<int>(std::ceil((xmin - ox0) / res - 0.5));
    const int col1 = static_cast<int>(std::floor((xmax - ox0) / res - 0.5));
    if (row < 0 || row >= h || col0 < 0 || col1 >= w) return true;  // off the map
    const std::uint8_t* line = costs.data() + static_cast<std::size_t>(row) * w;
    for (int col = col0; col <= col1; ++col)
      if (line[col] == kLethalCost) return true;
  }
  return false;
}

double FootprintChecker::free_travel(const geometry::Pose2& p) const {
  // The centre cell alone first: everything within the circumscribed radius.
  const double centre = point_bound(map_, p.x, p.y) - circumscribed_m_ - padding_m_;
  if (centre > 0.0) return centre;
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  double bound = std::numeric_limits<double>::infinity();
  for (const auto& q : outline_) {
    bound = std::min(bound,
                     point_bound(map_, p.x + c * q.x() - s * q.y(), p.y + s * q.x() + c * q.y()));
  }
  // Every point of the outline is within half a spacing of a sample.
  return bound - 0.5 * outline_spacing_m_ - padding_m_;
}

double FootprintChecker::clearance(double x, double y, double yaw) const {
  if (collides(x, y, yaw)) return 0.0;
  const double c = std::cos(yaw), s = std::sin(yaw);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& q : outline_) {
    const double px = x + c * q.x() - s * q.y();
    const double py = y + s * q.x() + c * q.y();
    int cx = 0;
    int cy = 0;
    if (!map_.world_to_cell(px, py, cx, cy)) return 0.0;
    best = std::min({best, map_.distance_to_lethal(cx, cy), edge_distance(map_, px, py)});
  }
  return std::max(0.0, best);
}

double FootprintChecker::travel(std::span<const geometry::Pose2> poses) const {
  double sum = 0.0;
  for (std::size_t k = 0; k + 1 < poses.size(); ++k) {
    const double dx = poses[k + 1].x - poses[k].x, dy = poses[k + 1].y - poses[k].y;
    sum += std::sqrt(dx * dx + dy * dy) +
           circumscribed_m_ * std::abs(geometry::angle_diff(poses[k + 1].yaw, poses[k].yaw));
  }
  return sum;
}

bool FootprintChecker::motion_collides(std::span<const geometry::Pose2> poses,
                                       bool first_known_free, double start_free_travel) const {
  if (poses.empty()) return false;
  const auto& first = poses.front();
  if (!first_known_free && collides(first.x, first.y, first.yaw)) return true;
  const double fine_m = 0.25 * map_.resolution();
  // The motion is parametrised by "travel": no point of the body moves
  // farther than this [m] (translation plus the circumscribed radius times
  // the turn) from one step's start to its end.
  std::size_t i = 0;
  double t = 0.0;  // within step i
  auto travel_of = [&](std::size_t k) {
    const auto& a = poses[k];
    const auto& b = poses[k + 1];
    const double dx = b.x - a.x, dy = b.y - a.y;
    return std::sqrt(dx * dx + dy * dy) +
           circumscribed_m_ * std::abs(geometry::angle_diff(b.yaw, a.yaw));
  };
  auto pose_at = [&](std::size_t k, double u) {
    const auto& a = poses[k];
    const auto& b = poses[k + 1];
    const double dyaw = geometry::angle_diff(b.yaw, a.yaw);
    return geometry::Pose2{a.x + u * (b.x - a.x), a.y + u * (b.y - a.y), a.yaw + u * dyaw};
  };
  // Moves the cursor `distance` of travel ahead; false past the end.
  auto advance = [&](double distance) {
    while (i + 1 < poses.size()) {
      const double travel = travel_of(i);
      const double left = (1.0 - t) * travel;
      if (distance < left) {
        t += distance / travel;
        return true;
      }
      distance -= left;
      ++i;
      t = 0.0;
    }
    return false;
  };
  // Invariant: the pose at the cursor is free.
  bool at_start = true;
  while (i + 1 < poses.size()) {
    const double bound =
        at_start && start_free_travel >= 0.0 ? start_free_travel : free_travel(pose_at(i, t));
    at_start = false;
    if (bound > 0.5 * fine_m) {
      // No point of the body can reach a lethal centre within this travel.
      if (!advance(bound)) return false;
    } else {
      if (!advance(fine_m)) {
        const auto& last = poses.back();
        return collides(last.x, last.y, last.yaw);
      }
      const auto q = pose_at(i, t);
      if (collides(q.x, q.y, q.yaw)) return true;
    }
  }
  return false;
}

}  // namespace we::mapping
