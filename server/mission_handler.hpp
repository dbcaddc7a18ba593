#pragma once

#include <string_view>

#include "server/beast.hpp"
#include "server/server_context.hpp"

namespace we::server {

/// The mission commands, until stored missions and schedules land:
///   POST /api/v1/missions/run    {"rings": [NAME, ...], "closure_s": s, "dead_band_s": s,
///                                 "retries_per_ring": n, "on_ring_failure": "skip"|"abort",
///                                 "return_to_start": bool, "name": text}  (rings required)
///   POST /api/v1/missions/pause | /resume | /abort
///   POST /api/v1/rings/teach     {"name": NAME, "collar_height_m": m, "inner_diameter_m": m}
///                                (the ring under the chamber; refused without RTK fixed)
/// 202 when the robot queued it (what became of it is in telemetry
/// `mission` and the events), 400 naming the field, 404 for an unknown
/// ring, 409 when the robot refused it.
Response handle_mission(const Request& req, ServerContext& ctx, std::string_view path);

}  // namespace we::server
