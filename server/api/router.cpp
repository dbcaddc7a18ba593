#include "server/api/router.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "robot/mapping/costmap.hpp"
#include "server/api/auth_handler.hpp"
#include "server/api/command_route.hpp"
#include "server/api/costmap_png.hpp"
#include "server/api/history_handler.hpp"
#include "server/api/json_codec.hpp"
#include "server/api/metrics.hpp"
#include "server/api/openapi.hpp"
#include "server/api/plan_handler.hpp"
#include "server/api/schedule_handler.hpp"
#include "server/api/site_handler.hpp"
#include "server/api/static_files.hpp"

namespace we::server {

Response json_response(unsigned version, bool keep_alive, http::status status,
                       const nlohmann::json& body) {
  Response res{status, version};
  res.set(http::field::server, "wetexplorer");
  res.set(http::field::content_type, "application/json");
  res.set(http::field::cache_control, "no-store");
  res.keep_alive(keep_alive);
  res.body() = body.dump();
  res.prepare_payload();
  return res;
}

namespace {

Response json_response(const Request& req, http::status status, const nlohmann::json& body) {
  return server::json_response(req.version(), req.keep_alive(), status, body);
}

}  // namespace

namespace {

Response status(const Request& req, ServerContext& ctx) {
  // The telemetry part is serialized once per telemetry frame (20 Hz), not
  // per request: it is most of the work of the most polled route. The
  // server's own figures are spliced in fresh.
  const auto t = ctx.robot.telemetry();
  const auto telemetry = ctx.status_body.get(t.seq, [&t] { return telemetry_to_json(t).dump(); });
  const nlohmann::json extra{
      {"version", ctx.info.version},
      {"site", ctx.info.site_name},
      {"uptime_s",
       std::chrono::duration<double>(std::chrono::steady_clock::now() - ctx.started).count()},
      {"websocket_clients", ctx.hub.size()},
      {"connections", ctx.connections.load()},
      {"refused_connections", ctx.refused_connections.load()},
      {"websocket_dropped_telemetry", ctx.hub.dropped()}};
  Response res = json_response(req, http::status::ok, nlohmann::json::object());
  // {"telemetry..."} + {"extra..."} -> {"telemetry...","extra..."}
  std::string body = *telemetry;
  body.pop_back();
  const std::string more = extra.dump();
  body += ',';
  body.append(more, 1, std::string::npos);
  res.body() = std::move(body);
  res.prepare_payload();
  return res;
}

// The robot's costmap (no-go zones, collars, run-time obstacles, inflated)
// as a PNG; the headers place it in map: cell (0, 0) of the grid is the
// image's bottom-left pixel, its lower-left corner at the origin.
Response costmap_png(const Request& req, ServerContext& ctx) {
  const auto costmap = ctx.robot.costmap();
  if (!costmap) return error_response(req, http::status::service_unavailable, "no costmap yet");
  // Encoded once per costmap: it changes only when obstacles are added or
  // cleared.
  const auto png =
      ctx.costmap_png.get(costmap, [&costmap] { return encode_costmap_png(*costmap); });
  Response res{http::status::ok, req.version()};
  res.set(http::field::server, "wetexplorer");
  res.set(http::field::content_type, "image/png");
  res.set(http::field::cache_control, "no-store");
  auto number = [](double v) {
    std::ostringstream m;
    m.precision(12);
    m << v;
    return m.str();
  };
  res.set("X-Costmap-Resolution-M", number(costmap->resolution()));
  res.set("X-Costmap-Origin-X-M", number(costmap->origin_x()));
  res.set("X-Costmap-Origin-Y-M", number(costmap->origin_y()));
  res.keep_alive(req.keep_alive());
  if (req.method() != http::verb::head) res.body() = *png;
  res.prepare_payload();
  if (req.method() == http::verb::head) res.content_length(png->size());
  return res;
}

Response static_file(const Request& req, ServerContext& ctx) {
  auto path = resolve_static(ctx.web_root, to_std(req.target()));
  if (!path) return error_response(req, http::status::bad_request, "bad path");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(*path, ec)) {
    // Dashboard routes without a file extension fall back to the app shell.
    if (path->extension().empty()) {
      path = ctx.web_root / "index.html";
    }
    if (!std::filesystem::is_regular_file(*path, ec)) {
      return error_response(req, http::status::not_found,
                            "not found: " + std::string(to_std(req.target())));
    }
  }
  std::ifstream in(*path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  Response res{http::status::ok, req.version()};
  res.set(http::field::server, "wetexplorer");
  res.set(http::field::content_type, std::string(mime_type(path->string())));
  // Vite names assets by content hash, so they can be cached for good.
  const bool hashed = path->parent_path().filename() == "assets";
  res.set(http::field::cache_control, hashed ? "public, max-age=31536000, immutable" : "no-cache");
  res.keep_alive(req.keep_alive());
  if (req.method() != http::verb::head) res.body() = ss.str();
  res.prepare_payload();
  if (req.method() == http::verb::head)
    res.content_length(static_cast<std::uint64_t>(ss.str().size()));
  return res;
}

}  // namespace

std::string unknown_member(const nlohmann::json& object,
                           std::initializer_list<std::string_view> known,
                           const std::string& prefix) {
  for (const auto& [name, value] : object.items()) {
    if (std::find(known.begin(), known.end(), name) == known.end()) return prefix + name;
  }
  return "";
}

std::optional<BodyFault> refuse_body(const std::string& body) {
  if (body.empty()) return std::nullopt;
  const auto j = nlohmann::json::parse(body, nullptr, false);
  if (j.is_object() && j.empty()) return std::nullopt;
  const std::string field = j.is_object() ? j.begin().key() : "";
  return BodyFault{"this command takes no body (or {})" +
                       (field.empty() ? std::string() : ": unknown member '" + field + "'"),
                   field};
}

Response problem_response(unsigned version, bool keep_alive, http::status st,
                          const std::string& message, const std::string& field,
                          const nlohmann::json& extra) {
  return problem_response(version, keep_alive, st, message, field, &extra);
}

Response problem_response(unsigned version, bool keep_alive, http::status st,
                          const std::string& message, const std::string& field,
                          const nlohmann::json* extra) {
  nlohmann::json body{{"type", "about:blank"},
                      {"title", std::string(to_std(http::obsolete_reason(st)))},
                      {"status", static_cast<unsigned>(st)},
                      {"detail", message},
                      {"error", message}};
  if (!field.empty()) body["field"] = field;
  // Extensions never replace the problem's own members (RFC 9457 3.1).
  if (extra != nullptr)
    for (const auto& [key, value] : extra->items())
      if (!body.contains(key)) body[key] = value;
  Response res = server::json_response(version, keep_alive, st, body);
  res.set(http::field::content_type, "application/problem+json");
  return res;
}

Response error_response(const Request& req, http::status st, const std::string& message,
                        const std::string& field) {
  return problem_response(req.version(), req.keep_alive(), st, message, field);
}

namespace {
// ASCII lower case: host names and media types compare case-insensitively.
std::string lowercase(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}
}  // namespace

std::string origin_mismatch(const Request& req) {
  const std::string_view origin = to_std(req[http::field::origin]);
  if (origin.empty()) return {};
  const std::string_view host = to_std(req[http::field::host]);
  const auto scheme_end = origin.find("://");
  const std::string_view origin_host =
      scheme_end == std::string_view::npos ? origin : origin.substr(scheme_end + 3);
  if (origin_host == host) return {};
  return "Origin '" + std::string(origin) + "' does not match Host '" + std::string(host) + "'";
}

std::optional<Response> refuse_unknown_host(const Request& req,
                                            const std::vector<std::string>& host_names) {
  const std::string_view host_port = to_std(req[http::field::host]);
  if (host_port.empty()) return error_response(req, http::status::bad_request, "no Host header");
  std::string_view host = host_port;
  if (host.front() == '[') {  // [v6]:port
    host = host.substr(1, host.find(']') == std::string_view::npos ? 0 : host.find(']') - 1);
  } else if (const auto colon = host.rfind(':'); colon != std::string_view::npos) {
    host = host.substr(0, colon);
  }
  beast::error_code ec;
  net::ip::make_address(std::string(host), ec);
  if (!ec) return std::nullopt;
  const std::string lower = lowercase(host);
  for (const auto& name : host_names) {
    if (lower == lowercase(name)) return std::nullopt;
  }
  return error_response(req, http::status::misdirected_request,
                        "Host '" + std::string(host_port) +
                            "' is not this robot (server.host_names, or an IP address)");
}

std::optional<Response> refuse_cross_site(const Request& req) {
  const auto method = req.method();
  if (method == http::verb::get || method == http::verb::head || method == http::verb::options)
    return std::nullopt;
  if (path_of(req) != "/api/v1/robot/estop") {
    if (auto why = origin_mismatch(req); !why.empty())
      return error_response(req, http::status::forbidden, why);
  }
  if (!req.body().empty()) {
    std::string type = lowercase(to_std(req[http::field::content_type]));
    type = type.substr(0, type.find(';'));
    while (!type.empty() && type.back() == ' ') type.pop_back();
    if (type != "application/json") {
      return error_response(req, http::status::unsupported_media_type,
                            "a request body must be Content-Type: application/json (got '" +
                                std::string(to_std(req[http::field::content_type])) + "')");
    }
  }
  return std::nullopt;
}

bool is_deferred(const Request& req) {
  return is_command_route(req) ||
         (req.method() == http::verb::post && path_of(req) == "/api/v1/plan") ||
         is_history_route(req) || is_store_route(req) || is_auth_route(req) || is_site_route(req);
}

void handle_request_async(const Request& req, ServerContext& ctx, const Caller& caller,
                          const net::any_io_executor& ex, std::function<void(Reply)> reply) {
  if (is_command_route(req)) return handle_command(req, ctx, ex, std::move(reply));
  if (is_auth_route(req)) return handle_auth(req, ctx, caller, std::move(reply));
  if (is_history_route(req)) return handle_history(req, ctx, std::move(reply));
  if (is_store_route(req)) return handle_store(req, ctx, ex, std::move(reply));
  if (is_site_route(req)) return handle_site(req, ctx, ex, std::move(reply));
  if (is_deferred(req)) return handle_plan(req, ctx, std::move(reply));
  reply(handle_request(req, ctx));
}

Response method_not_allowed(const Request& req, const char* allow) {
  auto res = error_response(
      req, http::status::method_not_allowed,
      std::string(to_std(req.method_string())) + " is not allowed here: use " + allow);
  res.set(http::field::allow, allow);
  return res;
}

std::string_view path_of(const Request& req) {
  const std::string_view target = to_std(req.target());
  return target.substr(0, target.find('?'));
}

Response handle_request(const Request& req, ServerContext& ctx) {
  // The session has matched the route table already (routes.hpp): the
  // method is the route's; the deferred routes never come here.
  const std::string_view path = path_of(req);

  if (path == "/healthz") {
    return json_response(req, http::status::ok, {{"status", "ok"}});
  }
  if (path == "/metrics") {
    Response res{http::status::ok, req.version()};
    res.set(http::field::server, "wetexplorer");
    res.set(http::field::content_type, "text/plain; version=0.0.4; charset=utf-8");
    res.set(http::field::cache_control, "no-store");
    res.keep_alive(req.keep_alive());
    res.body() = render_metrics(ctx);
    res.prepare_payload();
    return res;
  }
  if (path.starts_with("/api/")) {
    if (path == "/api/v1/status") {
      return status(req, ctx);
    }
    if (path == "/api/v1/openapi.json") {
      Response res = json_response(req, http::status::ok, nlohmann::json::object());
      res.body() = openapi_json(ctx.info.version);
      res.prepare_payload();
      return res;
    }
    if (path == "/api/v1/config") {
      Response res = json_response(req, http::status::ok, nlohmann::json::object());
      res.body() = ctx.info.config_json;
      res.prepare_payload();
      return res;
    }
    if (path == "/api/v1/zones") {
      const auto site = ctx.robot.site();
      if (!site) return error_response(req, http::status::service_unavailable, "no site yet");
      Response res = json_response(req, http::status::ok, zones_to_geojson(*site));
      res.set(http::field::content_type, "application/geo+json");
      return res;
    }
    if (path == "/api/v1/costmap.png") {
      return costmap_png(req, ctx);
    }
    if (path == "/api/v1/site") {
      // The robot's site now: a ring taught since the start is in it.
      const auto site = ctx.robot.site();
      if (!site) return error_response(req, http::status::service_unavailable, "no site yet");
      const auto body = ctx.site_body.get(site, [&site] { return site_to_json(*site).dump(); });
      Response res = json_response(req, http::status::ok, nlohmann::json::object());
      res.body() = *body;
      res.prepare_payload();
      return res;
    }
    if (path == "/api/v1/robot/navigation/path") {
      const auto [p, seq] = ctx.robot.navigation_path();
      nlohmann::json poses = nlohmann::json::array();
      if (p)
        for (const auto& q : *p) poses.push_back({q.x, q.y, q.yaw, q.reverse});
      return json_response(
          req, http::status::ok,
          {{"seq", seq}, {"path", poses}, {"path_format", "[x_m, y_m, yaw_rad, reverse]"}});
    }
    if (path == "/api/v1/ws") {
      return error_response(req, http::status::upgrade_required, "this is a WebSocket endpoint");
    }
    return error_response(req, http::status::not_found, "no such endpoint: " + std::string(path));
  }
  const auto method = req.method();
  if (method != http::verb::get && method != http::verb::head)
    return method_not_allowed(req, "GET, HEAD");  // the dashboard's files
  return static_file(req, ctx);
}

}  // namespace we::server
