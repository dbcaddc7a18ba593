#include "robot/site/site.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>

namespace we::site {

namespace {
constexpr std::array<std::pair<NoGoKind, std::string_view>, 5> kKindNames{{
    {NoGoKind::kVegetation, "vegetation"},
    {NoGoKind::kPond, "pond"},
    {NoGoKind::kCollar, "collar"},
    {NoGoKind::kBoundary, "boundary"},
    {NoGoKind::kOther, "other"},
}};
constexpr std::array<std::pair<ObstacleKind, std::string_view>, 2> kObstacleNames{{
    {ObstacleKind::kVegetation, "vegetation"},
    {ObstacleKind::kPost, "post"},
}};
constexpr std::array<std::pair<GroundKind, std::string_view>, 2> kGroundNames{{
    {GroundKind::kSoft, "soft"},
    {GroundKind::kWater, "water"},
}};

template <class Kind, std::size_t N>
std::optional<Kind> kind_from(const std::array<std::pair<Kind, std::string_view>, N>& names,
                              std::string_view s) {
  for (const auto& [k, name] : names) {
    if (name == s) return k;
  }
  return std::nullopt;
}
template <class Kind, std::size_t N>
std::string_view name_of(const std::array<std::pair<Kind, std::string_view>, N>& names, Kind kind) {
  for (const auto& [k, name] : names) {
    if (k == kind) return name;
  }
  return names[0].second;
}

// Sign of the turn a -> b -> c: > 0 left, < 0 right, 0 collinear.
double turn(const geometry::Vec2& a, const geometry::Vec2& b, const geometry::Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// Whether segments ab and cd share a point (touching and collinear overlap count).
bool segments_meet(const geometry::Vec2& a, const geometry::Vec2& b, const geometry::Vec2& c,
                   const geometry::Vec2& d) {
  const double d1 = turn(c, d, a), d2 = turn(c, d, b), d3 = turn(a, b, c), d4 = turn(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  auto on = [](const geometry::Vec2& p, const geometry::Vec2& q, const geometry::Vec2& r) {
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return (d1 == 0 && on(c, d, a)) || (d2 == 0 && on(c, d, b)) || (d3 == 0 && on(a, b, c)) ||
         (d4 == 0 && on(a, b, d));
}

// A zone must be a simple polygon: finite vertices, no repeated vertex, an
// area, no edge crossing or touching another (a bow-tie's inside is
// ambiguous to the even-odd rule, the costmap's and the grader's alike).
// O(n^2) in the vertices: zones are drawn by hand, tens of vertices.
void check_polygon(std::vector<std::string>& errors, const std::string& field,
                   const geometry::Polygon& polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) {
    errors.push_back(field + ": needs at least 3 vertices (got " + std::to_string(n) + ")");
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(polygon[i].x()) || !std::isfinite(polygon[i].y())) {
      errors.push_back(field + "[" + std::to_string(i) + "]: is not a finite point");
      return;
    }
    if ((polygon[i] - polygon[(i + 1) % n]).norm() < 1e-9) {
      errors.push_back(field + "[" + std::to_string(i) + "]: repeats the next vertex");
      return;
    }
  }
  if (std::abs(geometry::signed_area(polygon)) < 1e-6) {
    errors.push_back(field + ": has zero area");
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // the closing edge meets the first at vertex 0
      if (segments_meet(polygon[i], polygon[(i + 1) % n], polygon[j], polygon[(j + 1) % n])) {
        errors.push_back(field + ": crosses itself (edge " + std::to_string(i) + " meets edge " +
                         std::to_string(j) + ")");
        return;
      }
    }
  }
}
}  // namespace

std::string_view to_string(ObstacleKind kind) { return name_of(kObstacleNames, kind); }
std::optional<ObstacleKind> obstacle_kind_from_string(std::string_view s) {
  return kind_from(kObstacleNames, s);
}
std::string_view to_string(GroundKind kind) { return name_of(kGroundNames, kind); }
std::optional<GroundKind> ground_kind_from_string(std::string_view s) {
  return kind_from(kGroundNames, s);
}

std::string_view to_string(NoGoKind kind) {
  for (const auto& [k, name] : kKindNames) {
    if (k == kind) return name;
  }
  return "other";
}

std::optional<NoGoKind> no_go_kind_from_string(std::string_view s) {
  for (const auto& [k, name] : kKindNames) {
    if (name == s) return k;
  }
  return std::nullopt;
}

const Ring* Site::find_ring(std::string_view ring_name) const {
  for (const auto& r : rings)
    if (r.name == ring_name) return &r;
  return nullptr;
}

Ring* Site::find_ring(std::string_view ring_name) {
  return const_cast<Ring*>(std::as_const(*this).find_ring(ring_name));
}

std::array<double, 4> extent(const Site& site) {
  std::array<double, 4> e{site.start_pose.x, site.start_pose.y, site.start_pose.x,
                          site.start_pose.y};
  auto grow = [&](const geometry::Vec2& p) {
    e = {std::min(e[0], p.x()), std::min(e[1], p.y()), std::max(e[2], p.x()),
         std::max(e[3], p.y())};
  };
  for (const auto& z : site.no_go_zones) {
    for (const auto& v : z.polygon) grow(v);
  }
  for (const auto& r : site.rings) grow(r.p_map);
  for (const auto& p : site.demo_route) grow(p);
  return e;
}

std::vector<std::string> Site::validate() const {
  std::vector<std::string> errors;
  auto add = [&](const std::string& field, const std::string& msg) {
    errors.push_back(field + ": " + msg);
  };
  if (name.empty()) add("name", "must not be empty");
  if (!(datum.lat_deg >= -90 && datum.lat_deg <= 90)) {
    add("datum.lat_deg", "must be within [-90, 90] (got " + std::to_string(datum.lat_deg) + ")");
  }
  if (!(datum.lon_deg >= -180 && datum.lon_deg <= 180)) {
    add("datum.lon_deg", "must be within [-180, 180] (got " + std::to_string(datum.lon_deg) + ")");
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < rings.size(); ++i) {
    const Ring& r = rings[i];
    const std::string f = "rings[" + std::to_string(i) + "]";
    if (r.name.empty()) add(f + ".name", "must not be empty");
    if (!names.insert(r.name).second) add(f + ".name", "duplicate ring name '" + r.name + "'");
    if (!(r.inner_diameter_m > 0.05 && r.inner_diameter_m < 1.0)) {
      add(f + ".inner_diameter_m",
          "must be within (0.05, 1.0) m (got " + std::to_string(r.inner_diameter_m) + ")");
    }
    if (!(r.collar_height_m >= 0.0 && r.collar_height_m < 0.5)) {
      add(f + ".collar_height_m",
          "must be within [0, 0.5) m (got " + std::to_string(r.collar_height_m) + ")");
    }
    if (!std::isfinite(r.p_map.x()) || !std::isfinite(r.p_map.y()))
      add(f, "position is not finite");
  }
  for (std::size_t i = 0; i < no_go_zones.size(); ++i) {
    const auto& z = no_go_zones[i];
    check_polygon(errors, "no_go_zones[" + std::to_string(i) + "].polygon", z.polygon);
  }
  for (std::size_t i = 0; i < sim.obstacles.size(); ++i) {
    const auto& o = sim.obstacles[i];
    const std::string f = "sim.obstacles[" + std::to_string(i) + "]";
    if (!(o.radius_m > 0.0 && o.radius_m < 10.0))
      add(f + ".radius_m", "must be within (0, 10) m (got " + std::to_string(o.radius_m) + ")");
    if (!(o.height_m > 0.0 && o.height_m < 20.0))
      add(f + ".height_m", "must be within (0, 20) m (got " + std::to_string(o.height_m) + ")");
    if (!std::isfinite(o.p_map.x()) || !std::isfinite(o.p_map.y()))
      add(f, "position is not finite");
  }
  for (std::size_t i = 0; i < sim.ground.size(); ++i) {
    const auto& g = sim.ground[i];
    const std::string f = "sim.ground[" + std::to_string(i) + "]";
    check_polygon(errors, f + ".polygon", g.polygon);
    if (!(g.slip_factor >= 1.0 && g.slip_factor <= 10.0))
      add(f + ".slip_factor", "must be within [1, 10] (got " + std::to_string(g.slip_factor) + ")");
    if (!(g.sinkage_m >= 0.0 && g.sinkage_m <= 0.3))
      add(f + ".sinkage_m", "must be within [0, 0.3] m (got " + std::to_string(g.sinkage_m) + ")");
  }
  // Where things lie against the zones: a ring or the start inside a zone
  // the robot may not enter (its own collar disc aside), or outside the
  // boundary, can never be reached or left.
  const auto place_errors = [&](const std::string& f, const std::string& what,
                                const geometry::Vec2& p) {
    bool has_boundary = false, inside_boundary = false;
    for (std::size_t i = 0; i < no_go_zones.size(); ++i) {
      const auto& z = no_go_zones[i];
      if (z.polygon.size() < 3) continue;
      if (z.kind == NoGoKind::kBoundary) {
        has_boundary = true;
        inside_boundary = inside_boundary || geometry::contains(z.polygon, p);
      } else if (z.kind != NoGoKind::kCollar && geometry::contains(z.polygon, p)) {
        add(f, what + " lies inside no_go_zones[" + std::to_string(i) + "] ('" + z.name + "', " +
                   std::string(to_string(z.kind)) + ")");
      }
    }
    if (has_boundary && !inside_boundary) add(f, what + " lies outside the site's boundary");
  };
  for (std::size_t i = 0; i < rings.size(); ++i) {
    if (std::isfinite(rings[i].p_map.x()) && std::isfinite(rings[i].p_map.y()))
      place_errors("rings[" + std::to_string(i) + "]", "ring '" + rings[i].name + "'",
                   rings[i].p_map);
  }
  if (!std::isfinite(start_pose.x) || !std::isfinite(start_pose.y) ||
      !std::isfinite(start_pose.yaw)) {
    add("start_pose", "is not finite");
  } else {
    place_errors("start_pose", "the start", {start_pose.x, start_pose.y});
  }
  for (std::size_t i = 0; i < demo_route.size(); ++i) {
    if (!std::isfinite(demo_route[i].x()) || !std::isfinite(demo_route[i].y()))
      add("demo_route[" + std::to_string(i) + "]", "is not a finite point");
  }
  if (!(std::abs(sim.slope_east) <= 0.5 && std::abs(sim.slope_north) <= 0.5))
    add("sim.slope", "grades must be within [-0.5, 0.5] m/m");
  if (!demo_route.empty() && demo_route.size() < 2) add("demo_route", "needs at least 2 waypoints");
  return errors;
}

}  // namespace we::site
