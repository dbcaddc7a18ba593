#include "robot/sim/contact_monitor.hpp"

#include <algorithm>
#include <cmath>

#include "robot/geometry/polygon.hpp"

namespace we::sim {

namespace {

using geometry::Vec2;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Proper or touching intersection of segments ab and cd.
bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

// Outer radius of a collar: the PVC wall is about 5 mm thick.
constexpr double kCollarWallM = 0.005;

}  // namespace

ContactMonitor::ContactMonitor(const site::Site& world, double length_m, double width_m)
    : half_length_(0.5 * length_m), half_width_(0.5 * width_m) {
  for (const auto& o : world.sim.obstacles) {
    circles_.push_back({std::string(site::to_string(o.kind)) + " '" + o.name + "'", o.p_map,
                        o.radius_m, o.kind == site::ObstacleKind::kPost});
  }
  for (const auto& r : world.rings) {
    circles_.push_back(
        {"collar '" + r.name + "'", r.p_map, 0.5 * r.inner_diameter_m + kCollarWallM, false});
  }
  for (const auto& z : world.no_go_zones) {
    if (z.polygon.size() < 3) continue;
    Zone zone{std::string(site::to_string(z.kind)) + " '" + z.name + "'",
              z.polygon,
              {1e300, 1e300, -1e300, -1e300},
              z.kind == site::NoGoKind::kBoundary};
    for (const auto& v : z.polygon) {
      zone.box = {std::min(zone.box[0], v.x()), std::min(zone.box[1], v.y()),
                  std::max(zone.box[2], v.x()), std::max(zone.box[3], v.y())};
    }
    zones_.push_back(std::move(zone));
  }
  circle_contact_.assign(circles_.size(), false);
  zone_contact_.assign(zones_.size(), false);
}

void ContactMonitor::add_obstacle(const site::Obstacle& o) {
  circles_.push_back({std::string(site::to_string(o.kind)) + " '" + o.name + "'", o.p_map,
                      o.radius_m, o.kind == site::ObstacleKind::kPost});
  circle_contact_.push_back(false);
}

std::array<Vec2, 4> ContactMonitor::corners(const geometry::Pose2& p) const {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  auto at = [&](double x, double y) { return Vec2(p.x + c * x - s * y, p.y + s * x + c * y); };
  return {at(half_length_, half_width_), at(-half_length_, half_width_),
          at(-half_length_, -half_width_), at(half_length_, -half_width_)};
}

bool ContactMonitor::touches(const geometry::Pose2& p, const Circle& circle) const {
  // The circle's centre in base_link, clamped onto the rectangle.
  const double dx = circle.c.x() - p.x, dy = circle.c.y() - p.y;
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  const double bx = c * dx + s * dy, by = -s * dx + c * dy;
  const double qx = std::clamp(bx, -half_length_, half_length_);
  const double qy = std::clamp(by, -half_width_, half_width_);
  return std::hypot(bx - qx, by - qy) < circle.r;
}

bool ContactMonitor::touches(const std::array<Vec2, 4>& rect, const Zone& z) const {
  if (z.boundary) {
    // Leaving the boundary: a corner outside it.
    return std::any_of(rect.begin(), rect.end(),
                       [&](const Vec2& v) { return !geometry::contains(z.polygon, v); });
  }
  double min_x = rect[0].x(), max_x = min_x, min_y = rect[0].y(), max_y = min_y;
  for (const auto& v : rect) {
    min_x = std::min(min_x, v.x());
    max_x = std::max(max_x, v.x());
    min_y = std::min(min_y, v.y());
    max_y = std::max(max_y, v.y());
  }
  if (max_x < z.box[0] || min_x > z.box[2] || max_y < z.box[1] || min_y > z.box[3]) return false;
  for (const auto& v : rect) {
    if (geometry::contains(z.polygon, v)) return true;
  }
  if (geometry::contains(geometry::Polygon(rect.begin(), rect.end()), z.polygon.front()))
    return true;
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec2& a = rect[i];
    const Vec2& b = rect[(i + 1) % 4];
    for (std::size_t k = 0; k < z.polygon.size(); ++k) {
      if (segments_intersect(a, b, z.polygon[k], z.polygon[(k + 1) % z.polygon.size()]))
        return true;
    }
  }
  return false;
}

std::vector<ContactEvent> ContactMonitor::update(const geometry::Pose2& p, time::Time stamp,
                                                 std::optional<std::size_t> pressing) {
  std::vector<ContactEvent> events;
  for (std::size_t i = 0; i < circles_.size(); ++i) {
    const bool now = pressing == i || touches(p, circles_[i]);
    if (now && !circle_contact_[i]) {
      ++collisions_;
      events.push_back({ContactEvent::Kind::kCollision, stamp, circles_[i].what});
    }
    circle_contact_[i] = now;
  }
  const auto rect = corners(p);
  for (std::size_t i = 0; i < zones_.size(); ++i) {
    const bool now = touches(rect, zones_[i]);
    if (now && !zone_contact_[i]) {
      ++no_go_entries_;
      events.push_back({ContactEvent::Kind::kNoGoEntry, stamp, zones_[i].what});
    }
    zone_contact_[i] = now;
  }
  return events;
}

std::optional<std::size_t> ContactMonitor::blocking(const geometry::Pose2& from,
                                                    const geometry::Pose2& to) const {
  for (std::size_t i = 0; i < circles_.size(); ++i) {
    const Circle& c = circles_[i];
    if (c.rigid && touches(to, c) && !touches(from, c)) return i;
  }
  return std::nullopt;
}

}  // namespace we::sim
