#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>

#include "server/api/beast.hpp"
#include "server/api/server_context.hpp"

namespace we::server {

/// A robot command a route has read and validated, ready to post.
struct PreparedCommand {
  runtime::Command command;
  nlohmann::json extra = nlohmann::json::object();  ///< merged into the reply (navigate's goal)
  /// How a refusal by RobotHandle::post() (before the loop) is answered.
  http::status refused_status = http::status::conflict;
  std::string refused_field = {};
};
/// A route's answer: a refusal of the request itself, or a command to post.
using Prepared = std::variant<Response, PreparedCommand>;

/// The routes that command the robot (POST only):
///   /api/v1/robot/{estop,estop/release,demo,sample,navigate,navigate/cancel}
///   /api/v1/robot/lift/{home,lower,raise}
///   /api/v1/missions/{run,pause,resume,abort}, /api/v1/rings/teach (mission_handler.hpp)
bool is_command_route(const Request& req);

/// Posts the route's command as a tracked command and answers with what
/// became of it (issue "API v1", errors and outcomes): 200 {"id",
/// "outcome": "accepted", "message"} when the loop applied it within
/// server.command_reply_timeout_s, 409 problem+json {"command_id",
/// "outcome": "refused", "detail": the reason} when the loop (or the handle)
/// refused it, else 202 {"id", "outcome": "queued"}; the outcome then comes
/// on the WebSocket's events channel as {"type": "command", "id", ...}.
/// `ex` runs the reply's timer.
void handle_command(const Request& req, ServerContext& ctx, const net::any_io_executor& ex,
                    std::function<void(Reply)> reply);

/// Where and how long a command's answer waits (handle_command's rules).
struct CommandReplyTo {
  unsigned version = 11;  ///< the request's HTTP version
  bool keep_alive = true;
  runtime::RobotHandle robot;
  double timeout_s = 0.5;         ///< server.command_reply_timeout_s
  net::any_io_executor executor;  ///< runs the timer
};
/// Posts a prepared command and answers as handle_command does; callable
/// from any thread (the site routes post from the store's).
void post_command(PreparedCommand command, const CommandReplyTo& to,
                  std::function<void(Reply)> reply);

/// The JSON of an outcome, as REST replies and WebSocket messages carry it.
nlohmann::json outcome_to_json(const runtime::CommandOutcome& outcome);

}  // namespace we::server
