#include "server/api/access.hpp"

#include "server/api/router.hpp"
#include "server/api/routes.hpp"

namespace we::server {

const char* to_string(Access access) {
  switch (access) {
    case Access::kPublic:
      return "public";
    case Access::kViewer:
      return "viewer";
    case Access::kOperator:
      return "operator";
    case Access::kAdmin:
      return "admin";
  }
  return "admin";
}

Access required_access(const Request& req, bool estop_requires_login) {
  const std::string_view path = path_of(req);
  if (!is_api_path(path)) return Access::kPublic;  // the dashboard's files
  const auto m = match_route(req.method(), path);
  if (m.route == nullptr) return Access::kOperator;  // answered 404 anyway
  if (m.route->path == "/api/v1/robot/estop" && estop_requires_login) return Access::kViewer;
  const auto method = req.method();
  return method == http::verb::get || method == http::verb::head ? m.route->read : m.route->change;
}

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::string request_token(const Request& req) {
  const std::string_view auth = to_std(req[http::field::authorization]);
  // RFC 6750 2.1: the scheme is case-insensitive.
  if (auth.size() > 7 && (auth.substr(0, 7) == "Bearer " || auth.substr(0, 7) == "bearer "))
    return std::string(trim(auth.substr(7)));
  // RFC 6265 5.4: "name=value; name=value".
  std::string_view cookies = to_std(req[http::field::cookie]);
  while (!cookies.empty()) {
    const auto end = cookies.find(';');
    const std::string_view pair = trim(cookies.substr(0, end));
    if (const auto eq = pair.find('=');
        eq != std::string_view::npos && trim(pair.substr(0, eq)) == kSessionCookie)
      return std::string(trim(pair.substr(eq + 1)));
    if (end == std::string_view::npos) break;
    cookies.remove_prefix(end + 1);
  }
  return {};
}

std::string Caller::describe() const {
  std::string who_s =
      who ? who->user + " (" + db::to_string(who->role) + ")" : std::string("anonymous");
  return who_s + " from " + address;
}

bool Caller::has(Access access) const {
  if (access == Access::kPublic) return true;
  if (!who) return false;
  const int need = access == Access::kViewer ? 0 : access == Access::kOperator ? 1 : 2;
  const int have = who->role == db::Role::kViewer ? 0 : who->role == db::Role::kOperator ? 1 : 2;
  return have >= need;
}

std::optional<Response> refuse_access(const Request& req, const Caller& caller, Access access) {
  if (caller.has(access)) return std::nullopt;
  if (!caller.who) {
    auto res = error_response(req, http::status::unauthorized,
                              "log in first (POST /api/v1/auth/login), or send a token as "
                              "'Authorization: Bearer TOKEN'; a token that expired or was revoked "
                              "no longer works");
    res.set(http::field::www_authenticate, "Bearer realm=\"wetexplorer\"");
    return res;
  }
  return error_response(req, http::status::forbidden,
                        std::string(to_string(access)) + " access is needed here; " +
                            caller.who->user + " is " + db::to_string(caller.who->role));
}

}  // namespace we::server
