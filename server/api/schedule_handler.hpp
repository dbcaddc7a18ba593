#pragma once

#include <functional>

#include "server/api/beast.hpp"
#include "server/api/server_context.hpp"

namespace we::server {

/// Stored missions and schedules, answered on the scheduler's thread
/// (ScheduleService: its own connection, never an io thread):
///   GET  /api/v1/missions                  {"missions": [MISSION, ...]}
///   POST /api/v1/missions                  a mission body with "name" (mission_handler.hpp) -> 201
///   GET | PUT | DELETE /api/v1/missions/{id}
///   POST /api/v1/missions/{id}/run         starts it now, answered as a robot command
///                                          (command_route.hpp) with "mission_id"
///   GET  /api/v1/schedules                 {"schedules": [SCHEDULE, ...]}
///   POST /api/v1/schedules                 {"name", "mission_id", "kind": "interval"|"cron",
///        "anchor": TIME, "every_s": s (interval), "cron": "m h dom mon dow" (cron),
///        "window": {"start": "HH:MM", "end": "HH:MM"}, "catch_up": "skip"|"run_once",
///        "late_grace_s": s, "end": TIME, "enabled": bool} -> 201
///   GET | PUT | DELETE /api/v1/schedules/{id}
///   POST /api/v1/schedules/{id}/enable | /disable
///   GET  /api/v1/schedules/{id}/next?count=N   the next N runs, UTC and local (N <= 100)
///   GET  /api/v1/schedules/{id}/firings?limit=N what became of each occurrence, newest first
/// TIME is local to the mission's site ("2026-06-01T22:00") or an instant
/// ("...Z", "...+02:00"). 400 names the field, 404 an unknown id or ring,
/// 409 a name taken or a mission with runs, 503 when the scheduler is busy.
bool is_store_route(const Request& req);
void handle_store(const Request& req, ServerContext& ctx, const net::any_io_executor& ex,
                  std::function<void(Reply)> reply);

}  // namespace we::server
