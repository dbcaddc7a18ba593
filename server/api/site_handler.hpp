#pragma once

#include <functional>

#include "server/api/beast.hpp"
#include "server/api/server_context.hpp"

namespace we::server {

/// Sites, rings and no-go zones (issue "API v1"), read and written on the
/// store's thread (ScheduleService: its own connection, never an io thread):
///   GET  /api/v1/sites                      {"sites": [SUMMARY, ...]}
///   POST /api/v1/sites                      {"name", "datum": {"lat_deg", "lon_deg", "alt_m"},
///                                            "time_zone"} -> 201 SITE (no rings or zones yet)
///   GET | PUT | DELETE /api/v1/sites/{id}   PUT takes {"datum", "time_zone"}
///   PUT | DELETE /api/v1/sites/{id}/rings/{name}
///        PUT {"x_m", "y_m"} or {"lat_deg", "lon_deg"}, with "collar_height_m",
///        "inner_diameter_m", "tilt_rad": adds the ring or moves it; DELETE retires it
///        (its visits keep it)
///   GET | PUT /api/v1/sites/{id}/zones      the no-go zones as a GeoJSON FeatureCollection
/// The robot's own site ("robot": true) is the robot's to change: its ring
/// and zone edits are robot commands (EditSite; answered as commands are,
/// command_route.hpp: 200 accepted, 409 refused while a mission drives, 202
/// queued) that rebuild the costmap, and the robot stores them; its datum,
/// time zone and existence are not changed here (409). Another site's edits
/// are stored at once: {"outcome": "stored", ...}. An edit survives the next
/// start: the site file no longer overwrites what the API wrote.
bool is_site_route(const Request& req);
void handle_site(const Request& req, ServerContext& ctx, const net::any_io_executor& ex,
                 std::function<void(Reply)> reply);

}  // namespace we::server
