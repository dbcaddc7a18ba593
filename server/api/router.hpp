#pragma once

#include <functional>
#include <initializer_list>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "server/api/beast.hpp"
#include "server/api/server_context.hpp"

namespace we::server {

/// Request -> response, touching no socket (Beast's handle_request role),
/// for the routes answered at once; the route table (routes.hpp) has
/// already refused unknown paths and methods and checked the caller.
Response handle_request(const Request& req, ServerContext& ctx);
/// True for the routes answered by another thread (handle_request_async):
/// robot commands (the loop's outcome), plan previews, the history reads,
/// stored missions and schedules, logins and users.
bool is_deferred(const Request& req);
struct Caller;
/// Every route: those answered by another thread (POST /api/v1/plan, on the
/// robot's planning worker) call `reply` later, the rest at once. `caller`
/// has passed the access table (access.hpp) already.
/// `ex` is the session's: it runs the timers of command replies.
void handle_request_async(const Request& req, ServerContext& ctx, const Caller& caller,
                          const net::any_io_executor& ex, std::function<void(Reply)> reply);

/// Cross-site request guard, checked before any route: a request that can
/// change something (any method but GET, HEAD and OPTIONS) is refused with
/// 403 when it carries an Origin that does not name the Host it was sent
/// to (a page from elsewhere, posting as a form or with text/plain to
/// avoid a preflight), and with 415 when it has a body that is not
/// application/json. The e-stop is exempt from the Origin check: stopping
/// the robot is allowed to anyone who can reach it.
std::optional<Response> refuse_cross_site(const Request& req);
/// 421 (Misdirected Request) unless the Host header is an IP address or one
/// of `host_names` (with any port), 400 without a Host: checked on every
/// request, GETs included, so a DNS-rebinding page cannot read the robot.
std::optional<Response> refuse_unknown_host(const Request& req,
                                            const std::vector<std::string>& host_names);
/// Empty when `req` has no Origin or its host:port is the Host header; else
/// the reason.
std::string origin_mismatch(const Request& req);

/// The first member of a JSON object whose name is not in `known` (nested
/// objects by their dotted path, e.g. "goal.z_m"), or "" when there is none:
/// a typo in a body is refused, not ignored.
std::string unknown_member(const nlohmann::json& object,
                           std::initializer_list<std::string_view> known,
                           const std::string& prefix = "");

/// What is wrong with the body of a request that takes none ("" or {}
/// are fine): the message and the first member's name.
struct BodyFault {
  std::string message;
  std::string field;
};
std::optional<BodyFault> refuse_body(const std::string& body);

/// A JSON response for a request of HTTP `version` with `keep_alive`
/// (given as values, for a reply that is sent after the request is gone).
Response json_response(unsigned version, bool keep_alive, http::status status,
                       const nlohmann::json& body);

/// An RFC 9457 problem (application/problem+json): {"type": "about:blank",
/// "title": the status's reason, "status", "detail": message, "field": the
/// request field at fault when there is one}. "error" repeats the detail for
/// the clients of the first API version.
/// `extra` members are added to the problem (RFC 9457 3.2 extensions).
Response problem_response(unsigned version, bool keep_alive, http::status status,
                          const std::string& message, const std::string& field = "",
                          const nlohmann::json* extra = nullptr);
Response problem_response(unsigned version, bool keep_alive, http::status status,
                          const std::string& message, const std::string& field,
                          const nlohmann::json& extra);
Response error_response(const Request& req, http::status status, const std::string& message,
                        const std::string& field = "");
/// The answers of a deferred reply, made after the request is gone: its
/// HTTP version and keep-alive, kept by value.
struct Answers {
  unsigned version = 11;
  bool keep_alive = true;
  Response ok(http::status status, const nlohmann::json& body) const {
    return json_response(version, keep_alive, status, body);
  }
  Response error(http::status status, const std::string& message,
                 const std::string& field = "") const {
    return problem_response(version, keep_alive, status, message, field);
  }
};
/// 405 with the Allow header RFC 9110 requires, naming the methods the
/// route has ("GET, HEAD", "POST").
Response method_not_allowed(const Request& req, const char* allow);
/// The request target's path, without the query.
std::string_view path_of(const Request& req);

}  // namespace we::server
