#include "server/api/command_route.hpp"

#include <memory>

#include "server/api/mission_handler.hpp"
#include "server/api/router.hpp"

namespace we::server {

namespace {

Prepared demo(const Request& req) {
  nlohmann::json body;
  try {
    body = nlohmann::json::parse(req.body());
  } catch (const nlohmann::json::parse_error& e) {
    return error_response(req, http::status::bad_request,
                          std::string("body is not JSON: ") + e.what());
  }
  if (body.is_object()) {
    if (auto extra = unknown_member(body, {"enabled"}); !extra.empty())
      return error_response(req, http::status::bad_request,
                            "unknown member '" + extra + "' (the body is {\"enabled\": bool})",
                            extra);
  }
  if (!body.is_object() || !body.contains("enabled") || !body["enabled"].is_boolean()) {
    return error_response(req, http::status::bad_request, "body must be {\"enabled\": true|false}",
                          "enabled");
  }
  return PreparedCommand{runtime::SetDemo{body["enabled"].get<bool>()}};
}

Prepared sample(const Request& req) {
  std::string ring;
  if (!req.body().empty()) {
    const auto body = nlohmann::json::parse(req.body(), nullptr, false);
    if (body.is_discarded() || !body.is_object() ||
        (body.contains("ring") && !body["ring"].is_string())) {
      return error_response(req, http::status::bad_request, "body must be {} or {\"ring\": NAME}",
                            "ring");
    }
    if (auto extra = unknown_member(body, {"ring"}); !extra.empty())
      return error_response(req, http::status::bad_request,
                            "unknown member '" + extra + "': the body is {} or {\"ring\": NAME}",
                            extra);
    ring = body.value("ring", "");
  }
  return PreparedCommand{runtime::Sample{ring}};
}

// {"ring": NAME} or {"goal": {x_m, y_m, yaw_rad}}, optionally "align": false
// (stop at a ring's staging pose).
Prepared navigate(const Request& req, ServerContext& ctx) {
  const auto body = nlohmann::json::parse(req.body(), nullptr, false);
  const char* shape =
      "body must be {\"ring\": NAME} or {\"goal\": {\"x_m\": number, \"y_m\": number, "
      "\"yaw_rad\": number}}, with an optional \"align\": true|false";
  if (body.is_discarded() || !body.is_object())
    return error_response(req, http::status::bad_request, shape);
  std::string extra = unknown_member(body, {"ring", "goal", "align"});
  if (extra.empty() && body.contains("goal") && body["goal"].is_object())
    extra = unknown_member(body["goal"], {"x_m", "y_m", "yaw_rad"}, "goal.");
  if (!extra.empty())
    return error_response(req, http::status::bad_request,
                          "unknown member '" + extra + "': " + shape, extra);
  runtime::NavigateTo cmd;
  if (body.contains("align")) {
    if (!body["align"].is_boolean())
      return error_response(req, http::status::bad_request, "'align' must be true or false",
                            "align");
    cmd.align = body["align"].get<bool>();
  }
  nlohmann::json goal;
  if (body.contains("ring") && body["ring"].is_string()) {
    cmd.ring = body["ring"].get<std::string>();
    if (!ctx.robot.has_ring(cmd.ring)) {  // the robot's site: taught rings included
      return error_response(req, http::status::not_found,
                            "no ring named '" + cmd.ring + "' on site '" + ctx.info.site.name + "'",
                            "ring");
    }
    goal = {{"ring", cmd.ring}, {"align", cmd.align}};
  } else if (body.contains("goal") && body["goal"].is_object()) {
    const auto& g = body["goal"];
    if (!g.contains("x_m") || !g.contains("y_m") || !g["x_m"].is_number() ||
        !g["y_m"].is_number() || (g.contains("yaw_rad") && !g["yaw_rad"].is_number()))
      return error_response(req, http::status::bad_request, shape, "goal");
    cmd.pose =
        geometry::Pose2{g["x_m"].get<double>(), g["y_m"].get<double>(), g.value("yaw_rad", 0.0)};
    goal = {{"x_m", cmd.pose->x}, {"y_m", cmd.pose->y}, {"yaw_rad", cmd.pose->yaw}};
  } else {
    return error_response(req, http::status::bad_request, shape);
  }
  return PreparedCommand{cmd, {{"goal", goal}}};
}

// A command whose request has no body: one is refused, not ignored.
Prepared bodiless(const Request& req, runtime::Command command) {
  if (const auto bad = refuse_body(req.body()))
    return error_response(req, http::status::bad_request, bad->message, bad->field);
  return PreparedCommand{std::move(command)};
}

constexpr std::string_view kLift = "/api/v1/robot/lift/";

Prepared prepare(const Request& req, ServerContext& ctx, std::string_view path) {
  if (path == "/api/v1/robot/estop") return bodiless(req, runtime::EStop{});
  if (path == "/api/v1/robot/estop/release") return bodiless(req, runtime::ReleaseEStop{});
  if (path == "/api/v1/robot/demo") return demo(req);
  if (path == "/api/v1/robot/sample") return sample(req);
  if (path == "/api/v1/robot/navigate") return navigate(req, ctx);
  if (path == "/api/v1/robot/navigate/cancel") return bodiless(req, runtime::CancelNavigation{});
  if (path.starts_with(kLift)) {
    const std::string_view action = path.substr(kLift.size());
    using A = runtime::MoveLift::Action;
    for (const A a : {A::kHome, A::kLower, A::kRaise})
      if (action == runtime::to_string(a)) return bodiless(req, runtime::MoveLift{a});
  }
  if (path == "/api/v1/missions/pause") return bodiless(req, runtime::PauseMission{});
  if (path == "/api/v1/missions/resume") return bodiless(req, runtime::ResumeMission{});
  if (path == "/api/v1/missions/abort") return bodiless(req, runtime::AbortMission{});
  if (path == "/api/v1/missions/run") return prepare_mission_run(req, ctx);
  if (path == "/api/v1/rings/teach") return prepare_teach(req);
  return error_response(req, http::status::not_found, "no such endpoint: " + std::string(path));
}

}  // namespace

bool is_command_route(const Request& req) {
  const std::string_view path = path_of(req);
  return path == "/api/v1/robot/estop" || path == "/api/v1/robot/estop/release" ||
         path == "/api/v1/robot/demo" || path == "/api/v1/robot/sample" ||
         path == "/api/v1/robot/navigate" || path == "/api/v1/robot/navigate/cancel" ||
         path == "/api/v1/robot/lift/home" || path == "/api/v1/robot/lift/lower" ||
         path == "/api/v1/robot/lift/raise" || path == "/api/v1/missions/run" ||
         path == "/api/v1/missions/pause" || path == "/api/v1/missions/resume" ||
         path == "/api/v1/missions/abort" || path == "/api/v1/rings/teach";
}

nlohmann::json outcome_to_json(const runtime::CommandOutcome& o) {
  return {{"id", o.id},
          {"outcome", o.accepted ? "accepted" : "refused"},
          {"accepted", o.accepted},
          {"message", o.accepted ? (o.message.empty() ? "applied" : o.message) : o.message},
          {"sim_time_s", o.sim_time_s}};
}

void handle_command(const Request& req, ServerContext& ctx, const net::any_io_executor& ex,
                    std::function<void(Reply)> reply) {
  Prepared prepared = prepare(req, ctx, path_of(req));
  if (auto* refusal = std::get_if<Response>(&prepared)) return reply(std::move(*refusal));
  post_command(std::move(std::get<PreparedCommand>(prepared)),
               {req.version(), req.keep_alive(), ctx.robot, ctx.params.command_reply_timeout_s, ex},
               std::move(reply));
}

void post_command(PreparedCommand p, const CommandReplyTo& to, std::function<void(Reply)> reply) {
  const unsigned version = to.version;
  const bool keep_alive = to.keep_alive;
  const nlohmann::json extra = std::move(p.extra);
  // `reply` completes a deferred reply, which takes the first answer and
  // ignores the rest: the loop's outcome and the timer race for it. A bound
  // of 0 never waits: the outcome is only broadcast.
  const bool wait = to.timeout_s > 0.0;
  const auto r = to.robot.post(
      p.command, [reply, version, keep_alive, extra, wait](const runtime::CommandOutcome& o) {
        if (!wait) return;
        if (!o.accepted) {
          return reply(problem_response(version, keep_alive, http::status::conflict, o.message, "",
                                        {{"command_id", o.id}, {"outcome", "refused"}}));
        }
        nlohmann::json body = outcome_to_json(o);
        body.update(extra);
        reply(json_response(version, keep_alive, http::status::ok, body));
      });
  if (!r.accepted)
    return reply(
        problem_response(version, keep_alive, p.refused_status, r.message, p.refused_field));
  const auto queued = [reply, version, keep_alive, extra, id = r.id] {
    nlohmann::json body{{"id", id},
                        {"outcome", "queued"},
                        {"accepted", true},
                        {"message",
                         "queued; the outcome follows on the WebSocket's events channel as "
                         "{\"type\": \"command\", \"id\": " +
                             std::to_string(id) + "}"}};
    body.update(extra);
    reply(json_response(version, keep_alive, http::status::accepted, body));
  };
  if (!wait) return queued();
  auto timer = std::make_shared<net::steady_timer>(
      to.executor, std::chrono::duration_cast<net::steady_timer::duration>(
                       std::chrono::duration<double>(to.timeout_s)));
  timer->async_wait([timer, queued](beast::error_code) { queued(); });
}

}  // namespace we::server
