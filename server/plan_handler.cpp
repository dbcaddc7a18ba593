#include "server/plan_handler.hpp"

#include <algorithm>
#include <cmath>

#include "robot/mapping/costmap.hpp"
#include "robot/planning/hybrid_a_star.hpp"
#include "robot/planning/smoother.hpp"
#include "robot/planning/staging.hpp"

namespace we::server {

using nlohmann::json;

namespace {
PlanReply error(int status, const std::string& message) {
  return {status, json{{"error", message}}};
}
}  // namespace

PlanReply handle_plan(const std::string& body, ServerContext& ctx) {
  const json req = json::parse(body, nullptr, false);
  if (req.is_discarded() || !req.is_object()) {
    return error(400,
                 "body must be a JSON object: {\"ring\": NAME} or {\"goal\": {\"x_m\", \"y_m\", "
                 "\"yaw_rad\"}}");
  }
  const auto costmap = ctx.robot.costmap();
  if (!costmap) return error(503, "the robot has no costmap");
  const auto t = ctx.robot.telemetry();
  const geometry::Pose2 start{t.p_map_base.x(), t.p_map_base.y(), t.rpy_map_base.yaw};

  std::lock_guard lock(ctx.planning.mutex);
  if (ctx.planning.map != costmap) {
    ctx.planning.planner = std::make_unique<planning::HybridAStar>(*costmap, ctx.info.hybrid);
    ctx.planning.map = costmap;  // keeps the snapshot alive as long as its planner
  }
  planning::HybridAStar& planner = *ctx.planning.planner;
  geometry::Pose2 goal;
  json target;
  if (req.contains("ring")) {
    if (!req["ring"].is_string()) return error(400, "'ring' must be a ring name (string)");
    const auto name = req["ring"].get<std::string>();
    const auto& rings = ctx.info.site.rings;
    const auto it = std::find_if(rings.begin(), rings.end(),
                                 [&](const site::Ring& r) { return r.name == name; });
    if (it == rings.end())
      return error(404, "no ring named '" + name + "' on site '" + ctx.info.site.name + "'");
    const double bearing = std::atan2(it->p_map.y() - start.y, it->p_map.x() - start.x);
    const auto staging =
        planning::staging_pose(it->p_map, planner.checker(), ctx.info.staging, bearing);
    if (!staging) return error(409, "no collision-free staging pose around ring '" + name + "'");
    goal = staging->T_map_base;
    target = {{"ring", name}};
  } else if (req.contains("goal")) {
    const auto& g = req["goal"];
    if (!g.is_object() || !g.contains("x_m") || !g.contains("y_m") || !g["x_m"].is_number() ||
        !g["y_m"].is_number() || (g.contains("yaw_rad") && !g["yaw_rad"].is_number())) {
      return error(400, "'goal' must be {\"x_m\": number, \"y_m\": number, \"yaw_rad\": number}");
    }
    goal = {g["x_m"].get<double>(), g["y_m"].get<double>(), g.value("yaw_rad", 0.0)};
    target = {{"pose", true}};
  } else {
    return error(400, "give 'ring' or 'goal'");
  }

  auto result = planner.plan(start, goal);
  json out{{"status", planning::to_string(result.status)},
           {"message", result.message},
           {"iterations", result.iterations},
           {"search_ms", result.time_s * 1e3},
           {"start", {{"x_m", start.x}, {"y_m", start.y}, {"yaw_rad", start.yaw}}},
           {"goal", {{"x_m", goal.x}, {"y_m", goal.y}, {"yaw_rad", goal.yaw}}},
           {"target", target}};
  if (!result.ok()) return {422, out};
  const auto path = planning::smooth(result.path, planner.checker(),
                                     ctx.info.hybrid.min_turning_radius_m, ctx.info.smoother);
  const auto m = planning::measure(path, planner.checker(), ctx.info.hybrid.cost_penalty);
  json poses = json::array();
  for (const auto& p : path) poses.push_back({p.x, p.y, p.yaw, p.reverse});
  out["path"] = poses;
  out["path_format"] = "[x_m, y_m, yaw_rad, reverse]";
  out["length_m"] = m.length_m;
  out["cost"] = m.cost;
  out["min_clearance_m"] = m.min_clearance_m;
  out["direction_changes"] = m.direction_changes;
  return {200, out};
}

}  // namespace we::server
