#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "robot/mission/mission.hpp"
#include "server/beast.hpp"
#include "server/server_context.hpp"

namespace we::server {

/// The mission commands, until stored missions and schedules land:
///   POST /api/v1/missions/run    {"rings": [NAME, ...], "closure_s": s, "dead_band_s": s,
///                                 "retries_per_ring": n, "on_ring_failure": "skip"|"abort",
///                                 "return_to_start": bool, "optimise_order": bool,
///                                 "name": text}  (rings required)
///   POST /api/v1/missions/pause | /resume | /abort
///   POST /api/v1/rings/teach     {"name": NAME, "collar_height_m": m, "inner_diameter_m": m}
///                                (the ring under the chamber; refused without RTK fixed)
/// 202 when the robot queued it (what became of it is in telemetry
/// `mission` and the events), 400 naming the field, 404 for an unknown
/// ring, 409 when the robot refused it.
Response handle_mission(const Request& req, ServerContext& ctx, std::string_view path);

/// A request body's fault and the member it is in ("" for the body).
struct FieldError {
  std::string message;
  std::string field;
};
/// Reads a mission body ({"rings": [...], "closure_s": ..., ...} as above)
/// over `spec` (which holds the defaults), validating it; `stored` also
/// requires a name. Rings are not checked against the site (unknown_ring).
std::optional<FieldError> mission_spec_from_json(const nlohmann::json& body,
                                                 mission::MissionSpec& spec, bool stored);
/// "no ring named 'X' on site 'S'" for the first ring the robot's site
/// (taught rings included) does not have.
std::optional<std::string> unknown_ring(const mission::MissionSpec& spec, const ServerContext& ctx);

}  // namespace we::server
