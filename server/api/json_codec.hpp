#pragma once

#include <nlohmann/json.hpp>

#include "robot/runtime/types.hpp"
#include "robot/site/site.hpp"

namespace we::server {

/// The status/telemetry body shared by GET /api/v1/status and the WebSocket
/// "telemetry" message. Angles in radians, units in the key names.
nlohmann::json telemetry_to_json(const runtime::Telemetry& t);
nlohmann::json event_to_json(const runtime::Event& e);
/// The site for the dashboard: datum, rings and no-go zones in map metres.
nlohmann::json site_to_json(const site::Site& s);
/// The site's no-go zones (and its boundary) as a GeoJSON FeatureCollection
/// (RFC 7946): WGS84 [lon, lat] through the site's datum, each exterior ring
/// closed and counterclockwise; properties name, kind and polygon_m (the
/// vertices in map metres, as the site holds them).
nlohmann::json zones_to_geojson(const site::Site& s);
/// The other way: a FeatureCollection of Polygon features (exterior ring
/// only, closed, [lon, lat] or [lon, lat, alt]; properties "name" and "kind",
/// and polygon_m, which is ignored: the coordinates are what counts) to
/// zones in map metres through `ltp`. Empty on success; else what is wrong,
/// with `field` set to where ("features[2].geometry.coordinates").
std::string zones_from_geojson(const nlohmann::json& doc, const geometry::LocalTangentPlane& ltp,
                               std::vector<site::NoGoZone>& out, std::string& field);

}  // namespace we::server
