#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "server/api/auth_service.hpp"
#include "server/api/beast.hpp"

namespace we::server {

/// The browser's login cookie (HttpOnly, SameSite=Strict).
inline constexpr std::string_view kSessionCookie = "wetexplorer_session";

/// What a route asks of its caller.
enum class Access { kPublic, kViewer, kOperator, kAdmin };
const char* to_string(Access access);

/// Who may call a request: the route's (routes.hpp) access for its
/// method, the dashboard's files public; the e-stop needs a login when
/// `estop_requires_login`. A path no route matches is an operator's (the
/// session answers it 404 before this matters).
Access required_access(const Request& req, bool estop_requires_login);

/// The token a request carries: `Authorization: Bearer T`, else the login
/// cookie; "" when neither.
std::string request_token(const Request& req);

/// Who is asking: a user (by a live token) or nobody, from an address.
struct Caller {
  std::optional<Principal> who;
  std::string address;  ///< the client's IP address
  /// "ana (operator) from 192.168.4.20", "anonymous from 192.168.4.20".
  std::string describe() const;
  bool has(Access access) const;
};

/// 401 (no live token; WWW-Authenticate: Bearer) or 403 (a role too low)
/// as a problem, or empty when `caller` may go on.
std::optional<Response> refuse_access(const Request& req, const Caller& caller, Access access);

}  // namespace we::server
