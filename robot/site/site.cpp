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

void check_polygon(std::vector<std::string>& errors, const std::string& field,
                   const geometry::Polygon& polygon) {
  if (polygon.size() < 3) {
    errors.push_back(field + ": needs at least 3 vertices (got " + std::to_string(polygon.size()) +
                     ")");
  } else if (std::abs(geometry::signed_area(polygon)) < 1e-6) {
    errors.push_back(field + ": has zero area");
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
  if (!(std::abs(sim.slope_east) <= 0.5 && std::abs(sim.slope_north) <= 0.5))
    add("sim.slope", "grades must be within [-0.5, 0.5] m/m");
  if (!demo_route.empty() && demo_route.size() < 2) add("demo_route", "needs at least 2 waypoints");
  return errors;
}

}  // namespace we::site
