#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "robot/mission/mission.hpp"
#include "server/api/beast.hpp"
#include "server/api/command_route.hpp"
#include "server/api/server_context.hpp"

namespace we::server {

/// The mission commands (command_route.hpp posts them):
///   POST /api/v1/missions/run    {"rings": [NAME, ...], "closure_s": s, "dead_band_s": s,
///                                 "retries_per_ring": n, "on_ring_failure": "skip"|"abort",
///                                 "return_to_start": bool, "optimise_order": bool,
///                                 "name": text}  (rings required)
///   POST /api/v1/rings/teach     {"name": NAME, "collar_height_m": m, "inner_diameter_m": m}
///                                (the ring under the chamber; refused without RTK fixed)
/// 400 naming the field, 404 for an unknown ring.
Prepared prepare_mission_run(const Request& req, ServerContext& ctx);
Prepared prepare_teach(const Request& req);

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
