#include "server/router.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "server/json_codec.hpp"
#include "server/plan_handler.hpp"
#include "server/static_files.hpp"

namespace we::server {

namespace {

Response json_response(const Request& req, http::status status, const nlohmann::json& body) {
  Response res{status, req.version()};
  res.set(http::field::server, "wetexplorer");
  res.set(http::field::content_type, "application/json");
  res.set(http::field::cache_control, "no-store");
  res.keep_alive(req.keep_alive());
  res.body() = body.dump();
  res.prepare_payload();
  return res;
}

Response command_response(const Request& req, const runtime::CommandResult& r) {
  if (!r.accepted) return error_response(req, http::status::conflict, r.message);
  return json_response(req, http::status::accepted, {{"accepted", true}, {"message", r.message}});
}

Response status(const Request& req, ServerContext& ctx) {
  auto body = telemetry_to_json(ctx.robot.telemetry());
  body["version"] = ctx.info.version;
  body["site"] = ctx.info.site_name;
  body["uptime_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - ctx.started).count();
  body["websocket_clients"] = ctx.hub.size();
  return json_response(req, http::status::ok, body);
}

Response demo(const Request& req, ServerContext& ctx) {
  nlohmann::json body;
  try {
    body = nlohmann::json::parse(req.body());
  } catch (const nlohmann::json::parse_error& e) {
    return error_response(req, http::status::bad_request,
                          std::string("body is not JSON: ") + e.what());
  }
  if (!body.is_object() || !body.contains("enabled") || !body["enabled"].is_boolean()) {
    return error_response(req, http::status::bad_request, "body must be {\"enabled\": true|false}");
  }
  return command_response(req, ctx.robot.post(runtime::SetDemo{body["enabled"].get<bool>()}));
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

Response error_response(const Request& req, http::status st, const std::string& message) {
  return json_response(req, st, {{"error", message}});
}

Response handle_request(const Request& req, ServerContext& ctx) {
  const std::string_view target = to_std(req.target());
  const std::string_view path = target.substr(0, target.find('?'));
  const auto method = req.method();
  const bool get = method == http::verb::get || method == http::verb::head;

  if (path == "/healthz") {
    if (!get) return error_response(req, http::status::method_not_allowed, "use GET");
    return json_response(req, http::status::ok, {{"status", "ok"}});
  }
  if (path.starts_with("/api/")) {
    if (path == "/api/v1/status") {
      if (!get) return error_response(req, http::status::method_not_allowed, "use GET");
      return status(req, ctx);
    }
    if (path == "/api/v1/site") {
      if (!get) return error_response(req, http::status::method_not_allowed, "use GET");
      Response res = json_response(req, http::status::ok, nlohmann::json::object());
      res.body() = ctx.info.site_json;
      res.prepare_payload();
      return res;
    }
    if (path == "/api/v1/robot/estop") {
      // E-stop has no precondition: the robot accepts it in every mode.
      if (method != http::verb::post)
        return error_response(req, http::status::method_not_allowed, "use POST");
      return command_response(req, ctx.robot.post(runtime::EStop{}));
    }
    if (path == "/api/v1/robot/estop/release") {
      if (method != http::verb::post)
        return error_response(req, http::status::method_not_allowed, "use POST");
      return command_response(req, ctx.robot.post(runtime::ReleaseEStop{}));
    }
    if (path == "/api/v1/robot/demo") {
      if (method != http::verb::post)
        return error_response(req, http::status::method_not_allowed, "use POST");
      return demo(req, ctx);
    }
    if (path == "/api/v1/robot/sample") {
      if (method != http::verb::post)
        return error_response(req, http::status::method_not_allowed, "use POST");
      std::string ring;
      if (!req.body().empty()) {
        const auto body = nlohmann::json::parse(req.body(), nullptr, false);
        if (body.is_discarded() || !body.is_object() ||
            (body.contains("ring") && !body["ring"].is_string())) {
          return error_response(req, http::status::bad_request,
                                "body must be {} or {\"ring\": NAME}");
        }
        ring = body.value("ring", "");
      }
      return command_response(req, ctx.robot.post(runtime::Sample{ring}));
    }
    if (path == "/api/v1/plan") {
      if (method != http::verb::post)
        return error_response(req, http::status::method_not_allowed, "use POST");
      const PlanReply reply = handle_plan(req.body(), ctx);
      return json_response(req, static_cast<http::status>(reply.http_status), reply.body);
    }
    if (path == "/api/v1/ws") {
      return error_response(req, http::status::upgrade_required, "this is a WebSocket endpoint");
    }
    return error_response(req, http::status::not_found, "no such endpoint: " + std::string(path));
  }
  if (!get) return error_response(req, http::status::method_not_allowed, "static files: use GET");
  return static_file(req, ctx);
}

}  // namespace we::server
