#include "robot/planning/path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "robot/geometry/angles.hpp"
#include "robot/mapping/footprint_checker.hpp"

namespace we::planning {

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kFound:
      return "found";
    case PlanStatus::kNoPath:
      return "no_path";
    case PlanStatus::kStartInCollision:
      return "start_in_collision";
    case PlanStatus::kGoalInCollision:
      return "goal_in_collision";
    case PlanStatus::kTimeout:
      return "timeout";
    case PlanStatus::kIterationLimit:
      return "iteration_limit";
    case PlanStatus::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

PathMetrics measure(const Path& path, const mapping::FootprintChecker& checker,
                    double cost_penalty) {
  const auto& map = checker.map();
  PathMetrics m;
  m.min_clearance_m = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < path.size(); ++i) {
    int cx = 0;
    int cy = 0;
    double c = mapping::kLethalCost;
    if (map.world_to_cell(path[i].x, path[i].y, cx, cy)) c = map.cost(cx, cy);
    m.min_clearance_m =
        std::min(m.min_clearance_m, checker.clearance(path[i].x, path[i].y, path[i].yaw));
    m.max_abs_curvature = std::max(m.max_abs_curvature, std::abs(path[i].curvature));
    if (i == 0) continue;
    const double ds = std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
    m.length_m += ds;
    m.cost += ds * (1.0 + cost_penalty * c / mapping::kMaxNonObstacleCost);
    if (path[i].reverse != path[i - 1].reverse) ++m.direction_changes;
  }
  if (path.empty()) m.min_clearance_m = 0.0;
  return m;
}

namespace {

void fill_headings_and_curvature(Path& seg) {
  const std::size_t n = seg.size();
  if (n < 2) return;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = seg[i == 0 ? 0 : i - 1];
    const auto& b = seg[i + 1 < n ? i + 1 : n - 1];
    double tangent = std::atan2(b.y - a.y, b.x - a.x);
    if (seg[i].reverse) tangent += geometry::kPi;
    seg[i].yaw = geometry::wrap_angle(tangent);
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    // Menger curvature of three points: 4 * area / (|ab| |bc| |ca|).
    const double ax = seg[i - 1].x, ay = seg[i - 1].y;
    const double bx = seg[i].x, by = seg[i].y;
    const double cx = seg[i + 1].x, cy = seg[i + 1].y;
    const double cross = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    const double d =
        std::hypot(bx - ax, by - ay) * std::hypot(cx - bx, cy - by) * std::hypot(cx - ax, cy - ay);
    seg[i].curvature = d > 1e-12 ? 2.0 * cross / d : 0.0;
    if (seg[i].reverse) seg[i].curvature = -seg[i].curvature;
  }
  seg.front().curvature = n > 2 ? seg[1].curvature : 0.0;
  seg.back().curvature = n > 2 ? seg[n - 2].curvature : 0.0;
}

}  // namespace

Path resample(const Path& path, double spacing_m) {
  if (path.size() < 2 || !(spacing_m > 0.0)) return path;
  Path out;
  std::size_t start = 0;
  while (start + 1 < path.size()) {
    // A segment runs while the direction of travel stays the same.
    std::size_t end = start + 1;
    while (end + 1 < path.size() && path[end + 1].reverse == path[start + 1].reverse) ++end;
    const bool rev = path[start + 1].reverse;
    Path seg;
    seg.push_back(path[start]);
    seg.back().reverse = rev;
    double carry = 0.0;  // distance since the last emitted point
    for (std::size_t i = start + 1; i <= end; ++i) {
      const double x0 = path[i - 1].x, y0 = path[i - 1].y;
      const double dx = path[i].x - x0, dy = path[i].y - y0;
      const double len = std::hypot(dx, dy);
      double s = spacing_m - carry;
      while (s < len) {
        seg.push_back({x0 + dx * s / len, y0 + dy * s / len, 0.0, rev, 0.0});
        s += spacing_m;
      }
      carry = len - (s - spacing_m);
    }
    const auto& last = path[end];
    if (std::hypot(seg.back().x - last.x, seg.back().y - last.y) > 1e-9) {
      seg.push_back(last);
      seg.back().reverse = rev;
    }
    fill_headings_and_curvature(seg);
    if (!out.empty()) seg.erase(seg.begin());  // shared cusp point
    out.insert(out.end(), seg.begin(), seg.end());
    start = end;
  }
  out.front().reverse = path.size() > 1 ? path[1].reverse : false;
  return out;
}

}  // namespace we::planning
