#include "server/api/json_codec.hpp"

#include <algorithm>
#include <cmath>

#include "db/record_writer.hpp"
#include "robot/geometry/geodesy.hpp"
#include "robot/geometry/polygon.hpp"

namespace we::server {

using nlohmann::json;

namespace {

json storage_json(const runtime::SinkHealth& h) {
  json refused, failed;
  for (std::size_t k = 0; k < h.refused.size(); ++k) {
    const char* kind = db::to_string(static_cast<db::RecordKind>(k));
    refused[kind] = h.refused[k];
    failed[kind] = h.failed[k];
  }
  return {{"ok", h.ok},
          {"error", h.error},
          {"queued", h.queued},
          {"committed_seq", h.committed_seq},
          {"dropped", h.dropped},
          {"rows_per_s", h.rows_per_s},
          {"last_commit_ms", h.last_commit_ms},
          {"max_commit_ms", h.max_commit_ms},
          {"refused", refused},
          {"failed", failed}};
}

// Unknown numbers (NaN, or the -1 of "never") are null.
json number_or_null(double v, bool negative_is_unknown = false) {
  if (!std::isfinite(v) || (negative_is_unknown && v < 0.0)) return nullptr;
  return v;
}

json mission_json(const runtime::MissionTelemetry& m) {
  json rings = json::array();
  for (const auto& r : m.rings) {
    rings.push_back({{"ring", r.ring},
                     {"status", r.status},
                     {"attempts", r.attempts},
                     {"reached", r.reached},
                     {"reseated", r.reseated},
                     {"sealed", r.sealed},
                     {"targeting", r.targeting},
                     {"placement_error_m", number_or_null(r.placement_error_m, true)},
                     {"staging_time_s", number_or_null(r.staging_time_s, true)},
                     {"fluxes",
                      {{"co2", number_or_null(r.co2_flux)},
                       {"ch4", number_or_null(r.ch4_flux)},
                       {"n2o", number_or_null(r.n2o_flux)}}},
                     {"fault", r.fault}});
  }
  return {{"state", m.state},
          {"run_key", m.run_key},
          {"name", m.name},
          {"message", m.message},
          {"current", m.current < 0 ? json(nullptr) : json(m.current)},
          {"elapsed_s", m.elapsed_s},
          {"rings", rings}};
}

}  // namespace

json telemetry_to_json(const runtime::Telemetry& t) {
  return json{
      {"seq", t.seq},
      {"mode", t.simulated ? "sim" : "real"},
      {"robot_mode", runtime::to_string(t.mode)},
      {"sim_time_s", t.sim_time_s},
      {"pose",
       {{"frame", "map"},
        {"x_m", t.p_map_base.x()},
        {"y_m", t.p_map_base.y()},
        {"z_m", t.p_map_base.z()},
        {"roll_rad", t.rpy_map_base.roll},
        {"pitch_rad", t.rpy_map_base.pitch},
        {"yaw_rad", t.rpy_map_base.yaw}}},
      {"wgs84",
       {{"lat_deg", t.wgs84.lat_deg}, {"lon_deg", t.wgs84.lon_deg}, {"alt_m", t.wgs84.alt_m}}},
      {"twist", {{"vx_mps", t.twist.vx}, {"wz_rps", t.twist.wz}}},
      {"motors",
       {{"left_rpm", t.left_rpm},
        {"right_rpm", t.right_rpm},
        {"left_rpm_cmd", t.left_rpm_cmd},
        {"right_rpm_cmd", t.right_rpm_cmd}}},
      {"battery",
       {{"voltage_v", t.battery.voltage_v},
        {"current_a", t.battery.current_a},
        {"state_of_charge", t.battery.state_of_charge}}},
      {"odometry_distance_m", t.odometry_distance_m},
      {"localization",
       {{"position_sigma_m", t.position_sigma_m},
        {"yaw_sigma_rad", t.yaw_sigma_rad},
        {"gnss_ok", t.localization_gnss_ok}}},
      {"demo_laps", t.demo_laps},
      {"loop_overruns", t.loop_overruns},
      {"records_dropped", t.records_dropped},
      {"storage", storage_json(t.storage)},
      {"lift", {{"state", t.lift_state}, {"position_mm", t.lift_mm}}},
      {"sampling", {{"what", t.sampling}, {"closure_elapsed_s", t.closure_elapsed_s}}},
      {"gnss",
       {{"fix_type", t.gnss_fix_type},
        {"carr_soln", t.gnss_carr_soln},
        {"lat_deg", t.gnss_wgs84.lat_deg},
        {"lon_deg", t.gnss_wgs84.lon_deg},
        {"h_acc_m", t.gnss_h_acc_m},
        {"heading_deg", t.gnss_heading_deg},
        {"heading_valid", t.gnss_heading_valid}}},
      {"imu", {{"yaw_rate_rps", t.imu_yaw_rate_rps}}},
      {"perception",
       {{"detector", t.perception_detector},
        {"detected", t.perception_detected},
        {"ring", t.perception_ring},
        {"registered", t.perception_registered},
        {"x_m", t.p_map_ring_seen.x()},
        {"y_m", t.p_map_ring_seen.y()},
        {"z_m", t.p_map_ring_seen.z()},
        {"survey_offset_m", t.perception_survey_offset_m},
        {"overlap", t.perception_overlap},
        {"time_ms", t.perception_time_ms},
        {"age_s", t.perception_age_s},
        {"frames", t.perception_frames}}},
      {"navigation",
       {{"phase", t.navigation.phase},
        {"outcome", t.navigation.outcome},
        {"message", t.navigation.message},
        {"ring", t.navigation.ring},
        {"goal", t.navigation.has_goal ? json{{"x_m", t.navigation.goal.x},
                                              {"y_m", t.navigation.goal.y},
                                              {"yaw_rad", t.navigation.goal.yaw}}
                                       : json(nullptr)},
        {"distance_left_m", t.navigation.distance_left_m},
        {"eta_s", t.navigation.eta_s},
        {"tracking_error_m", t.navigation.tracking_error_m},
        {"tcp_error_m", t.navigation.tcp_error_m},
        {"staging_time_s", t.navigation.staging_time_s},
        {"plan_ms", t.navigation.plan_ms},
        {"path_length_m", t.navigation.path_length_m},
        {"replans", t.navigation.replans},
        {"path_seq", t.navigation.path_seq},
        {"targeting", t.navigation.targeting},
        {"target_frames", t.navigation.target_frames},
        {"controller", t.navigation.controller}}},
      {"mission", mission_json(t.mission)},
  };
}

json event_to_json(const runtime::Event& e) {
  return json{{"seq", e.seq},
              {"sim_time_s", e.sim_time_s},
              {"level", runtime::to_string(e.level)},
              {"kind", e.kind},
              {"message", e.message}};
}

json zones_to_geojson(const site::Site& s) {
  const geometry::LocalTangentPlane ltp(s.datum);
  json features = json::array();
  for (const auto& z : s.no_go_zones) {
    geometry::Polygon poly = z.polygon;
    // RFC 7946 3.1.6: exterior rings counterclockwise.
    if (geometry::signed_area(poly) < 0.0) std::reverse(poly.begin(), poly.end());
    json ring = json::array();
    json map = json::array();
    for (const auto& v : z.polygon) map.push_back({v.x(), v.y()});
    for (std::size_t i = 0; i <= poly.size(); ++i) {
      const auto& v = poly[i % poly.size()];  // the first vertex again closes it
      const auto geo = ltp.to_wgs84(geometry::Vec3(v.x(), v.y(), 0.0));
      ring.push_back({geo.lon_deg, geo.lat_deg});
    }
    features.push_back(
        {{"type", "Feature"},
         {"geometry", {{"type", "Polygon"}, {"coordinates", json::array({ring})}}},
         {"properties",
          {{"name", z.name}, {"kind", site::to_string(z.kind)}, {"polygon_m", map}}}});
  }
  return {{"type", "FeatureCollection"}, {"name", s.name}, {"features", features}};
}

std::string zones_from_geojson(const json& doc, const geometry::LocalTangentPlane& ltp,
                               std::vector<site::NoGoZone>& out, std::string& field) {
  out.clear();
  auto unknown = [](const json& object, std::initializer_list<std::string_view> known) {
    for (const auto& [name, value] : object.items())
      if (std::find(known.begin(), known.end(), name) == known.end()) return name;
    return std::string();
  };
  if (doc.is_object()) {
    if (auto extra = unknown(doc, {"type", "features", "name", "bbox"}); !extra.empty()) {
      field = extra;
      return "unknown member '" + extra + "'";
    }
  }
  if (!doc.is_object() || doc.value("type", json()) != "FeatureCollection" ||
      !doc.contains("features") || !doc["features"].is_array()) {
    field = "type";
    return "body must be a GeoJSON FeatureCollection: {\"type\": \"FeatureCollection\", "
           "\"features\": [...]}";
  }
  const auto& features = doc["features"];
  if (features.size() > runtime::EditSite::kMaxZones) {
    field = "features";
    return "at most " + std::to_string(runtime::EditSite::kMaxZones) + " zones";
  }
  for (std::size_t i = 0; i < features.size(); ++i) {
    const std::string at = "features[" + std::to_string(i) + "]";
    const auto& f = features[i];
    auto fail = [&](const std::string& where, const std::string& why) {
      field = at + where;
      return field + ": " + why;
    };
    if (!f.is_object() || f.value("type", json()) != "Feature")
      return fail("", "must be a GeoJSON Feature");
    if (auto extra = unknown(f, {"type", "geometry", "properties", "id", "bbox"}); !extra.empty())
      return fail("." + extra, "unknown member");
    const json shape = f.value("geometry", json());
    if (!shape.is_object() || shape.value("type", json()) != "Polygon" ||
        !shape.contains("coordinates") || !shape["coordinates"].is_array())
      return fail(".geometry", "must be a Polygon with coordinates");
    const auto& rings = shape["coordinates"];
    if (rings.size() != 1)
      return fail(".geometry.coordinates", "give one exterior ring: a zone here has no holes");
    const auto& ring = rings[0];
    if (!ring.is_array() || ring.size() < 4 ||
        ring.size() > runtime::EditSite::kMaxZoneVertices + 1)
      return fail(".geometry.coordinates",
                  "a ring of 4 to " + std::to_string(runtime::EditSite::kMaxZoneVertices + 1) +
                      " positions, the last the first again");
    site::NoGoZone zone;
    std::vector<geometry::Wgs84> geo;
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const auto& p = ring[k];
      const std::string where = ".geometry.coordinates[0][" + std::to_string(k) + "]";
      if (!p.is_array() || p.size() < 2 || p.size() > 3 || !p[0].is_number() || !p[1].is_number() ||
          (p.size() == 3 && !p[2].is_number()))
        return fail(where, "a position is [lon, lat] or [lon, lat, alt] in degrees");
      const double lon = p[0].get<double>();
      const double lat = p[1].get<double>();
      if (!(lon >= -180.0 && lon <= 180.0 && lat >= -90.0 && lat <= 90.0))
        return fail(where, "longitude within [-180, 180], latitude within [-90, 90] degrees");
      geo.push_back({lat, lon, 0.0});
    }
    if (geo.front().lat_deg != geo.back().lat_deg || geo.front().lon_deg != geo.back().lon_deg)
      return fail(".geometry.coordinates", "the ring must end where it starts (RFC 7946 3.1.6)");
    geo.pop_back();
    for (const auto& g : geo) zone.polygon.push_back(ltp.to_map(g).head<2>());
    const json props = f.value("properties", json::object());
    if (!props.is_object()) return fail(".properties", "must be an object");
    if (auto extra = unknown(props, {"name", "kind", "polygon_m"}); !extra.empty())
      return fail(".properties." + extra, "unknown member (name, kind)");
    zone.name = "zone-" + std::to_string(i + 1);
    if (props.contains("name")) {
      if (!props["name"].is_string() || props["name"].get<std::string>().empty())
        return fail(".properties.name", "must be a non-empty string");
      zone.name = props["name"].get<std::string>();
    }
    if (props.contains("kind")) {
      const auto kind = props["kind"].is_string()
                            ? site::no_go_kind_from_string(props["kind"].get<std::string>())
                            : std::nullopt;
      if (!kind)
        return fail(".properties.kind", "one of vegetation, pond, collar, boundary, other");
      zone.kind = *kind;
    }
    out.push_back(std::move(zone));
  }
  return "";
}

json site_to_json(const site::Site& s) {
  json rings = json::array();
  for (const auto& r : s.rings) {
    rings.push_back({{"name", r.name},
                     {"x_m", r.p_map.x()},
                     {"y_m", r.p_map.y()},
                     {"inner_diameter_m", r.inner_diameter_m},
                     {"collar_height_m", r.collar_height_m}});
  }
  json zones = json::array();
  for (const auto& z : s.no_go_zones) {
    json poly = json::array();
    for (const auto& v : z.polygon) poly.push_back({v.x(), v.y()});
    zones.push_back({{"name", z.name}, {"kind", site::to_string(z.kind)}, {"polygon_m", poly}});
  }
  json route = json::array();
  for (const auto& v : s.demo_route) route.push_back({v.x(), v.y()});
  return json{
      {"name", s.name},
      {"time_zone", s.time_zone},
      {"datum",
       {{"lat_deg", s.datum.lat_deg}, {"lon_deg", s.datum.lon_deg}, {"alt_m", s.datum.alt_m}}},
      {"start_pose",
       {{"x_m", s.start_pose.x}, {"y_m", s.start_pose.y}, {"yaw_rad", s.start_pose.yaw}}},
      {"rings", rings},
      {"no_go_zones", zones},
      {"demo_route_m", route}};
}

}  // namespace we::server
