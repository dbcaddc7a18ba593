#include "robot/site/site.hpp"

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
}  // namespace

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
    const std::string f = "no_go_zones[" + std::to_string(i) + "]";
    if (z.polygon.size() < 3) {
      add(f + ".polygon",
          "needs at least 3 vertices (got " + std::to_string(z.polygon.size()) + ")");
    } else if (std::abs(geometry::signed_area(z.polygon)) < 1e-6) {
      add(f + ".polygon", "has zero area");
    }
  }
  if (!demo_route.empty() && demo_route.size() < 2) add("demo_route", "needs at least 2 waypoints");
  return errors;
}

}  // namespace we::site
