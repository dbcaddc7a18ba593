#pragma once

#include <functional>

#include "server/api/beast.hpp"
#include "server/api/server_context.hpp"

namespace we::server {

/// POST /api/v1/plan: {"ring": "R3"} plans from the robot's current pose
/// estimate to that ring's staging pose; {"goal": {"x_m", "y_m", "yaw_rad"}}
/// to a pose. The plan runs on the robot's planning worker, never on an io
/// thread: `reply` gets the response there (200 with the smoothed path and
/// its measures, 422 when there is none), or at once for a bad request, an
/// unknown ring (404) or a busy planner (503: a preview never queues behind
/// the robot's own plans).
void handle_plan(const Request& req, ServerContext& ctx, std::function<void(Reply)> reply);

}  // namespace we::server
