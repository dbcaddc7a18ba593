#include "robot/planning/smoother.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::planning {

std::vector<std::string> SmootherParams::validate() const {
  std::vector<std::string> errors;
  auto bad = [&](const char* field, const char* rule, double v) {
    common::fail(errors, field, rule, v);
  };
  if (!(w_smooth > 0.0 && w_smooth < 0.5)) bad("w_smooth", "must be within (0, 0.5)", w_smooth);
  if (!(w_data >= 0.0 && w_data < 1.0)) bad("w_data", "must be within [0, 1)", w_data);
  if (!(tolerance > 0.0)) bad("tolerance", "must be > 0", tolerance);
  if (max_iterations < 1) bad("max_iterations", "must be >= 1", max_iterations);
  if (!(spacing_m > 0.0)) bad("spacing_m", "must be > 0 m", spacing_m);
  return errors;
}

namespace {

Path smooth_segment(const Path& seg, const SmootherParams& p) {
  Path out = seg;
  const std::size_t n = seg.size();
  if (n < 3) return out;
  for (int it = 0; it < p.max_iterations; ++it) {
    double change = 0.0;
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double dx = p.w_data * (seg[i].x - out[i].x) +
                        p.w_smooth * (out[i - 1].x + out[i + 1].x - 2.0 * out[i].x);
      const double dy = p.w_data * (seg[i].y - out[i].y) +
                        p.w_smooth * (out[i - 1].y + out[i + 1].y - 2.0 * out[i].y);
      out[i].x += dx;
      out[i].y += dy;
      change += dx * dx + dy * dy;
    }
    if (change < p.tolerance) break;
  }
  return out;
}

}  // namespace

Path smooth(const Path& raw, const mapping::FootprintChecker& checker, double min_turning_radius_m,
            const SmootherParams& params) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument("smoother: " + errors.front());
  const Path dense = resample(raw, params.spacing_m);
  if (dense.size() < 3) return dense;
  // Curvature estimates from 5 cm samples are noisy; allow 10 % over the limit.
  const double max_curvature = 1.1 / min_turning_radius_m;
  Path out;
  std::size_t start = 0;
  while (start + 1 < dense.size()) {
    std::size_t end = start + 1;
    while (end + 1 < dense.size() && dense[end + 1].reverse == dense[start + 1].reverse) ++end;
    Path seg(dense.begin() + static_cast<std::ptrdiff_t>(start),
             dense.begin() + static_cast<std::ptrdiff_t>(end) + 1);
    for (auto& p : seg) p.reverse = dense[start + 1].reverse;
    Path smoothed = resample(smooth_segment(seg, params), params.spacing_m);
    bool ok = true;
    for (std::size_t i = 1; i + 1 < smoothed.size() && ok; ++i)
      ok = std::abs(smoothed[i].curvature) <= max_curvature;
    // The body's whole sweep along the smoothed segment, not its poses alone.
    if (ok) {
      std::vector<geometry::Pose2> poses;
      poses.reserve(smoothed.size());
      for (const auto& q : smoothed) poses.push_back({q.x, q.y, q.yaw});
      ok = !checker.motion_collides(poses, false);
    }
    const Path& chosen = ok ? smoothed : seg;
    out.insert(out.end(), chosen.begin() + (out.empty() ? 0 : 1), chosen.end());
    start = end;
  }
  // Keep the exact start and goal headings (smoothing only moves interior points).
  Path final_path = resample(out, params.spacing_m);
  final_path.front().yaw = raw.front().yaw;
  final_path.back().yaw = raw.back().yaw;
  // Resampling the joined segments and the exact end headings (a turn on
  // the spot at either end) move the body too: the whole result must be
  // free, else the planner's own path (checked along its whole sweep) is it.
  std::vector<geometry::Pose2> poses;
  poses.reserve(final_path.size());
  for (const auto& q : final_path) poses.push_back({q.x, q.y, q.yaw});
  if (checker.motion_collides(poses, false)) return raw;
  return final_path;
}

}  // namespace we::planning
