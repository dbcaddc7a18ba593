#pragma once

#include "server/beast.hpp"
#include "server/server_context.hpp"

namespace we::server {

/// Request -> response, touching no socket (Beast's handle_request role).
/// Routes: GET /healthz, GET /api/v1/status, GET /api/v1/site,
/// POST /api/v1/robot/{estop,estop/release,demo}, and static files.
Response handle_request(const Request& req, ServerContext& ctx);

/// A JSON error body {"error": message} with the given status.
Response error_response(const Request& req, http::status status, const std::string& message);

}  // namespace we::server
