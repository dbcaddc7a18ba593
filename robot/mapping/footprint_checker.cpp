#include "robot/mapping/footprint_checker.hpp"

#include <cmath>
#include <stdexcept>

#include "robot/geometry/angles.hpp"

namespace we::mapping {

FootprintChecker::FootprintChecker(const Costmap& map, int angle_bins)
    : map_(map), bins_(angle_bins) {
  if (angle_bins < 1 || angle_bins > 3600) {
    throw std::invalid_argument("footprint checker: angle_bins must be within [1, 3600] (got " +
                                std::to_string(angle_bins) + ")");
  }
  const auto& fp = map.footprint();
  const double res = map.resolution();
  // Half a cell diagonal of margin: every cell the rectangle overlaps is listed.
  const double margin = 0.5 * res * std::sqrt(2.0);
  const double hl = 0.5 * fp.length_m + margin;
  const double hw = 0.5 * fp.width_m + margin;
  const int reach = static_cast<int>(std::ceil((fp.circumscribed_radius() + margin) / res)) + 1;
  offsets_.resize(static_cast<std::size_t>(bins_));
  for (int b = 0; b < bins_; ++b) {
    const double yaw = 2.0 * geometry::kPi * b / bins_;
    const double c = std::cos(yaw);
    const double s = std::sin(yaw);
    for (int dy = -reach; dy <= reach; ++dy) {
      for (int dx = -reach; dx <= reach; ++dx) {
        // Cell centre relative to the robot, rotated into base_link.
        const double px = dx * res;
        const double py = dy * res;
        const double bx = c * px + s * py - fp.center_offset_x_m;
        const double by = -s * px + c * py;
        if (std::abs(bx) <= hl && std::abs(by) <= hw)
          offsets_[static_cast<std::size_t>(b)].push_back({dx, dy});
      }
    }
  }
}

int FootprintChecker::bin_of(double yaw) const {
  double a = std::fmod(yaw, 2.0 * geometry::kPi);
  if (a < 0) a += 2.0 * geometry::kPi;
  return static_cast<int>(std::lround(a / (2.0 * geometry::kPi) * bins_)) % bins_;
}

bool FootprintChecker::collides(double x, double y, double yaw) const {
  return collides(x, y, bin_of(yaw));
}

bool FootprintChecker::collides(double x, double y, int bin) const {
  int cx = 0;
  int cy = 0;
  if (!map_.world_to_cell(x, y, cx, cy)) return true;
  const std::uint8_t c = map_.cost(cx, cy);
  if (c >= kInscribedCost) return true;
  if (c < map_.possibly_inscribed_cost()) return false;
  const auto& costs = map_.costs();
  const int w = map_.width();
  const int h = map_.height();
  for (const auto& o : offsets_[static_cast<std::size_t>(bin)]) {
    const int nx = cx + o.dx;
    const int ny = cy + o.dy;
    if (nx < 0 || ny < 0 || nx >= w || ny >= h) return true;
    if (costs[static_cast<std::size_t>(ny) * w + nx] == kLethalCost) return true;
  }
  return false;
}

}  // namespace we::mapping
