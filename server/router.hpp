#pragma once

#include <functional>

#include "server/beast.hpp"
#include "server/server_context.hpp"

namespace we::server {

/// Request -> response, touching no socket (Beast's handle_request role).
/// Routes: GET /healthz, GET /api/v1/status, GET /api/v1/site,
/// POST /api/v1/robot/{estop,estop/release,demo,sample,navigate,navigate/cancel},
/// GET /api/v1/robot/navigation/path, and static files.
Response handle_request(const Request& req, ServerContext& ctx);
/// True for the routes answered by another thread (handle_request_async).
bool is_deferred(const Request& req);
/// Every route: those answered by another thread (POST /api/v1/plan, on the
/// robot's planning worker) call `reply` later, the rest at once.
void handle_request_async(const Request& req, ServerContext& ctx,
                          std::function<void(Response)> reply);

/// A JSON error body {"error": message} with the given status.
Response error_response(const Request& req, http::status status, const std::string& message);

}  // namespace we::server
