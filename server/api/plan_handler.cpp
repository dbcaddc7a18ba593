#include "server/api/plan_handler.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "robot/navigation/planning_service.hpp"
#include "server/api/router.hpp"

namespace we::server {

using nlohmann::json;

namespace {

json pose_json(const geometry::Pose2& p) {
  return {{"x_m", p.x}, {"y_m", p.y}, {"yaw_rad", p.yaw}};
}

}  // namespace

void handle_plan(const Request& req, ServerContext& ctx, std::function<void(Reply)> reply) {
  const unsigned version = req.version();
  const bool keep_alive = req.keep_alive();
  auto error = [&](http::status st, const std::string& message, const std::string& field = "") {
    reply(problem_response(version, keep_alive, st, message, field));
  };
  const json body = json::parse(req.body(), nullptr, false);
  if (body.is_discarded() || !body.is_object()) {
    return error(http::status::bad_request,
                 "body must be a JSON object: {\"ring\": NAME} or {\"goal\": {\"x_m\", "
                 "\"y_m\", \"yaw_rad\"}}");
  }
  std::string extra = unknown_member(body, {"ring", "goal"});
  if (extra.empty() && body.contains("goal") && body["goal"].is_object())
    extra = unknown_member(body["goal"], {"x_m", "y_m", "yaw_rad"}, "goal.");
  if (!extra.empty())
    return error(http::status::bad_request,
                 "unknown member '" + extra +
                     "': the body is {\"ring\": NAME} or {\"goal\": "
                     "{\"x_m\", \"y_m\", \"yaw_rad\"}}",
                 extra);
  std::string ring;
  std::optional<geometry::Pose2> goal;
  json target;
  if (body.contains("ring")) {
    if (!body["ring"].is_string())
      return error(http::status::bad_request, "'ring' must be a ring name (string)", "ring");
    ring = body["ring"].get<std::string>();
    target = {{"ring", ring}};
  } else if (body.contains("goal")) {
    const auto& g = body["goal"];
    if (!g.is_object() || !g.contains("x_m") || !g.contains("y_m") || !g["x_m"].is_number() ||
        !g["y_m"].is_number() || (g.contains("yaw_rad") && !g["yaw_rad"].is_number())) {
      return error(http::status::bad_request,
                   "'goal' must be {\"x_m\": number, \"y_m\": number, \"yaw_rad\": number}");
    }
    goal = geometry::Pose2{g["x_m"].get<double>(), g["y_m"].get<double>(), g.value("yaw_rad", 0.0)};
    target = {{"pose", true}};
  } else {
    return error(http::status::bad_request, "give 'ring' or 'goal'");
  }
  if (!ring.empty() && !ctx.robot.has_ring(ring)) {  // the robot's site: taught rings included
    return error(http::status::not_found,
                 "no ring named '" + ring + "' on site '" + ctx.info.site.name + "'");
  }
  const auto preview = ctx.robot.preview_plan(
      ring, goal, [reply, version, keep_alive, target](navigation::PlanOutcome out) {
        json j{{"status", planning::to_string(out.status)},
               {"message", out.message},
               {"iterations", out.iterations},
               {"search_ms", out.search_ms},
               {"total_ms", out.total_ms},
               {"start", pose_json(out.start)},
               {"goal", pose_json(out.goal)},
               {"target", target}};
        if (!out.ok()) {
          reply(json_response(version, keep_alive, http::status::unprocessable_entity, j));
          return;
        }
        json poses = json::array();
        for (const auto& p : out.path) poses.push_back({p.x, p.y, p.yaw, p.reverse});
        j["path"] = poses;
        j["path_format"] = "[x_m, y_m, yaw_rad, reverse]";
        j["length_m"] = out.metrics.length_m;
        j["cost"] = out.metrics.cost;
        j["min_clearance_m"] = out.metrics.min_clearance_m;
        j["direction_changes"] = out.metrics.direction_changes;
        reply(json_response(version, keep_alive, http::status::ok, j));
      });
  using Status = runtime::RobotHandle::PreviewStatus;
  switch (preview.status) {
    case Status::kQueued:
      return;
    case Status::kBusy:
      return error(http::status::service_unavailable, preview.message + "; try again shortly");
    case Status::kUnknownRing:
      return error(http::status::not_found, preview.message);
    case Status::kNoGoal:
      return error(http::status::bad_request, preview.message);
    case Status::kNotRunning:
      return error(http::status::service_unavailable, preview.message);
  }
}

}  // namespace we::server
