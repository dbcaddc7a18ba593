#pragma once

#include <functional>

#include "server/api/access.hpp"
#include "server/api/beast.hpp"
#include "server/api/server_context.hpp"

namespace we::server {

/// Logins, tokens and users, answered on the login service's thread:
///   GET    /api/v1/auth/session        who the caller is, and whether the
///                                      first-start setup is open (public)
///   POST   /api/v1/auth/login          {"user", "password", "bearer"?: bool,
///                                      "label"?}: a session cookie, or with
///                                      "bearer" the token in the body (public)
///   POST   /api/v1/auth/setup          {"secret", "user", "password"}: the
///                                      first admin, with the one-time secret
///                                      the server printed (public, once)
///   POST   /api/v1/auth/logout         revokes the caller's token
///   GET    /api/v1/auth/tokens         the caller's tokens (?all=true: an
///                                      admin sees everyone's)
///   POST   /api/v1/auth/tokens         {"label", "ttl_days"?}: a script token
///                                      of the caller's, shown once
///   DELETE /api/v1/auth/tokens/{id}    revokes one (its WebSockets close)
///   GET    /api/v1/users               users (admin)
///   POST   /api/v1/users               {"name", "role", "password"} (admin)
///   GET    /api/v1/users/{name}        one, with its tokens (admin)
///   PUT    /api/v1/users/{name}        {"role"?, "password"?}; revokes the
///                                      user's tokens (admin)
///   DELETE /api/v1/users/{name}        (admin; never the last admin)
bool is_auth_route(const Request& req);
void handle_auth(const Request& req, ServerContext& ctx, const Caller& caller,
                 std::function<void(Reply)> reply);

/// The Set-Cookie value that stores `token` for `max_age_s`, or (empty
/// token) one that deletes the cookie; `secure` over TLS.
std::string session_cookie(const std::string& token, double max_age_s, bool secure);

}  // namespace we::server
