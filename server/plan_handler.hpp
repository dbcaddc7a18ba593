#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "server/server_context.hpp"

namespace we::server {

struct PlanReply {
  int http_status = 200;
  nlohmann::json body;
};

/// POST /api/v1/plan: {"ring": "R3"} plans from the robot's current pose
/// estimate to that ring's staging pose; {"goal": {"x_m", "y_m", "yaw_rad"}}
/// to a pose. Replies with the status, the smoothed path and its measures.
/// Runs on the calling io thread against the robot's costmap snapshot.
PlanReply handle_plan(const std::string& body, ServerContext& ctx);

}  // namespace we::server
