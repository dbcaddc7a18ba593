#include "server/api/routes.hpp"

#include <array>

namespace we::server {

namespace {

constexpr Access kPub = Access::kPublic;
constexpr Access kView = Access::kViewer;
constexpr Access kOp = Access::kOperator;
constexpr Access kAdm = Access::kAdmin;

// Who may do what (issue "API v1", roles): viewers read, operators drive,
// run missions, teach and move the lift, admins manage users; the e-stop is
// anyone's (required_access() applies server.auth.estop_requires_login).
constexpr std::array kRoutes = {
    Route{"/healthz", "GET", kPub, kPub},
    Route{"/metrics", "GET", kView, kView},  // a scraper sends a viewer's token
    Route{"/api/v1/openapi.json", "GET", kPub, kPub},
    Route{"/api/v1/auth/session", "GET", kPub, kPub},
    Route{"/api/v1/auth/login", "POST", kPub, kPub},
    Route{"/api/v1/auth/setup", "POST", kPub, kPub},
    Route{"/api/v1/auth/logout", "POST", kView, kView},
    Route{"/api/v1/auth/tokens", "GET, POST", kView, kView},
    Route{"/api/v1/auth/tokens/{id}", "DELETE", kView, kView},
    Route{"/api/v1/users", "GET, POST", kAdm, kAdm},
    Route{"/api/v1/users/{name}", "GET, PUT, DELETE", kAdm, kAdm},
    Route{"/api/v1/status", "GET"},
    Route{"/api/v1/config", "GET"},
    Route{"/api/v1/site", "GET"},
    Route{"/api/v1/zones", "GET"},
    Route{"/api/v1/costmap.png", "GET"},
    Route{"/api/v1/ws", "GET"},
    Route{"/api/v1/robot/estop", "POST", kPub, kPub},
    Route{"/api/v1/robot/estop/release", "POST"},
    Route{"/api/v1/robot/demo", "POST"},
    Route{"/api/v1/robot/sample", "POST"},
    Route{"/api/v1/robot/navigate", "POST"},
    Route{"/api/v1/robot/navigate/cancel", "POST"},
    Route{"/api/v1/robot/navigation/path", "GET"},
    Route{"/api/v1/robot/lift/home", "POST"},
    Route{"/api/v1/robot/lift/lower", "POST"},
    Route{"/api/v1/robot/lift/raise", "POST"},
    Route{"/api/v1/plan", "POST"},
    Route{"/api/v1/rings/teach", "POST"},
    Route{"/api/v1/sites", "GET, POST"},
    Route{"/api/v1/sites/{id}", "GET, PUT, DELETE"},
    Route{"/api/v1/sites/{id}/zones", "GET, PUT"},
    Route{"/api/v1/sites/{id}/rings/{name}", "PUT, DELETE"},
    Route{"/api/v1/missions/run", "POST"},
    Route{"/api/v1/missions/pause", "POST"},
    Route{"/api/v1/missions/resume", "POST"},
    Route{"/api/v1/missions/abort", "POST"},
    Route{"/api/v1/missions", "GET, POST"},
    Route{"/api/v1/missions/{id}", "GET, PUT, DELETE"},
    Route{"/api/v1/missions/{id}/run", "POST"},
    Route{"/api/v1/schedules", "GET, POST"},
    Route{"/api/v1/schedules/{id}", "GET, PUT, DELETE"},
    Route{"/api/v1/schedules/{id}/enable", "POST"},
    Route{"/api/v1/schedules/{id}/disable", "POST"},
    Route{"/api/v1/schedules/{id}/next", "GET"},
    Route{"/api/v1/schedules/{id}/firings", "GET"},
    Route{"/api/v1/runs", "GET"},
    Route{"/api/v1/runs/{id}", "GET"},
    Route{"/api/v1/fluxes", "GET"},
    Route{"/api/v1/samples", "GET"},
    Route{"/api/v1/poses", "GET"},
    Route{"/api/v1/events", "GET"},
    Route{"/api/v1/exports/{format}", "GET"},
};

// `loose`: an {id} matches any segment (to name the route a bad id missed).
bool matches(std::string_view pattern, std::string_view path, bool loose = false) {
  while (!pattern.empty() && !path.empty()) {
    const auto p_end = std::min(pattern.find('/', 1), pattern.size());
    const auto s_end = std::min(path.find('/', 1), path.size());
    const std::string_view p = pattern.substr(0, p_end);  // "/segment"
    const std::string_view s = path.substr(0, s_end);
    if (p.size() > 2 && p[1] == '{') {
      if (s.size() < 2) return false;  // an empty segment
      if (p == "/{id}" && !loose) {
        if (s[1] == '0') return false;
        for (const char c : s.substr(1))
          if (c < '0' || c > '9') return false;
      }
    } else if (p != s) {
      return false;
    }
    pattern.remove_prefix(p_end);
    path.remove_prefix(s_end);
  }
  return pattern.empty() && path.empty();
}

bool has_method(const Route& route, http::verb method) {
  if (method == http::verb::head) method = http::verb::get;
  const std::string_view name = to_std(http::to_string(method));
  std::string_view list = route.methods;
  while (!list.empty()) {
    const auto end = std::min(list.find(", "), list.size());
    if (list.substr(0, end) == name) return true;
    list.remove_prefix(std::min(end + 2, list.size()));
  }
  return false;
}

}  // namespace

std::span<const Route> routes() { return kRoutes; }

bool is_api_path(std::string_view path) {
  return path.starts_with("/api/") || path == "/api" || path == "/healthz" || path == "/metrics";
}

RouteMatch match_route(http::verb method, std::string_view path) {
  for (const auto& r : kRoutes)
    if (matches(r.path, path)) return {&r, has_method(r, method), nullptr};
  for (const auto& r : kRoutes)
    if (matches(r.path, path, true)) return {nullptr, false, &r};
  return {};
}

std::string allow_header(const Route& route) {
  std::string out(route.methods);
  if (const auto get = out.find("GET"); get != std::string::npos) out.insert(get + 3, ", HEAD");
  return out;
}

}  // namespace we::server
