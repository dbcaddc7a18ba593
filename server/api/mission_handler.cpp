#include "server/api/mission_handler.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <optional>

#include "server/api/router.hpp"

namespace we::server {

namespace {

// A field error of MissionSpec::validate() ("mission: closure_s: ...") names its field.
std::string field_of(const std::string& error) {
  std::string e = error;
  if (e.rfind("mission: ", 0) == 0) e = e.substr(9);
  const auto colon = e.find(':');
  std::string field = colon == std::string::npos ? "" : e.substr(0, colon);
  if (const auto bracket = field.find('['); bracket != std::string::npos) field.resize(bracket);
  return field;
}

}  // namespace

Prepared prepare_mission_run(const Request& req, ServerContext& ctx) {
  const auto body = nlohmann::json::parse(req.body(), nullptr, false);
  mission::MissionSpec spec;
  spec.closure_s = ctx.info.default_closure_s;
  spec.dead_band_s = ctx.info.default_dead_band_s;
  if (const auto bad = mission_spec_from_json(body, spec, false))
    return error_response(req, http::status::bad_request, bad->message, bad->field);
  if (const auto missing = unknown_ring(spec, ctx))
    return error_response(req, http::status::not_found, *missing, "rings");
  spec.site = ctx.info.site.name;
  return PreparedCommand{runtime::StartMission{spec}};
}

Prepared prepare_teach(const Request& req) {
  const auto body = nlohmann::json::parse(req.body(), nullptr, false);
  const char* shape =
      "body must be {\"name\": NAME} with optional \"collar_height_m\" and "
      "\"inner_diameter_m\" numbers";
  if (body.is_discarded() || !body.is_object())
    return error_response(req, http::status::bad_request, shape);
  if (auto extra = unknown_member(body, {"name", "collar_height_m", "inner_diameter_m"});
      !extra.empty())
    return error_response(req, http::status::bad_request, "unknown member '" + extra + "'", extra);
  if (!body.contains("name") || !body["name"].is_string())
    return error_response(req, http::status::bad_request, shape, "name");
  runtime::TeachRing cmd;
  cmd.name = body["name"].get<std::string>();
  for (const auto& [key, out] : {std::pair{"collar_height_m", &cmd.collar_height_m},
                                 std::pair{"inner_diameter_m", &cmd.inner_diameter_m}}) {
    if (!body.contains(key)) continue;
    if (!body[key].is_number())
      return error_response(req, http::status::bad_request,
                            std::string("'") + key + "' must be a number [m]", key);
    *out = body[key].get<double>();
  }
  return PreparedCommand{cmd, nlohmann::json::object(), http::status::bad_request, "name"};
}

std::optional<FieldError> mission_spec_from_json(const nlohmann::json& body,
                                                 mission::MissionSpec& spec, bool stored) {
  if (body.is_discarded() || !body.is_object())
    return FieldError{std::string("body must be a JSON object with ") +
                          (stored ? "\"name\": NAME and " : "") + "\"rings\": [NAME, ...]",
                      ""};
  if (auto extra =
          unknown_member(body, {"rings", "closure_s", "dead_band_s", "retries_per_ring",
                                "on_ring_failure", "return_to_start", "optimise_order", "name"});
      !extra.empty())
    return FieldError{"unknown member '" + extra + "'", extra};
  if (!body.contains("rings") || !body["rings"].is_array())
    return FieldError{"'rings' must be an array of ring names", "rings"};
  spec.rings.clear();
  for (const auto& r : body["rings"]) {
    if (!r.is_string()) return FieldError{"'rings' must be an array of ring names", "rings"};
    spec.rings.push_back(r.get<std::string>());
  }
  auto number = [&](const char* key, double& out) {
    if (!body.contains(key)) return true;
    if (!body[key].is_number()) return false;
    out = body[key].get<double>();
    return true;
  };
  if (!number("closure_s", spec.closure_s))
    return FieldError{"'closure_s' must be a number [s]", "closure_s"};
  if (!number("dead_band_s", spec.dead_band_s))
    return FieldError{"'dead_band_s' must be a number [s]", "dead_band_s"};
  if (body.contains("retries_per_ring")) {
    if (!body["retries_per_ring"].is_number_integer())
      return FieldError{"'retries_per_ring' must be an integer", "retries_per_ring"};
    const auto n = body["retries_per_ring"].get<std::int64_t>();
    spec.retries_per_ring = static_cast<int>(std::clamp<std::int64_t>(n, -1, 1000));
  }
  if (body.contains("on_ring_failure")) {
    const auto& p = body["on_ring_failure"];
    if (p == "skip") {
      spec.on_ring_failure = mission::RingFailurePolicy::kSkip;
    } else if (p == "abort") {
      spec.on_ring_failure = mission::RingFailurePolicy::kAbort;
    } else {
      return FieldError{"'on_ring_failure' must be \"skip\" or \"abort\"", "on_ring_failure"};
    }
  }
  if (body.contains("return_to_start")) {
    if (!body["return_to_start"].is_boolean())
      return FieldError{"'return_to_start' must be true or false", "return_to_start"};
    spec.return_to_start = body["return_to_start"].get<bool>();
  }
  if (body.contains("optimise_order")) {
    if (!body["optimise_order"].is_boolean())
      return FieldError{"'optimise_order' must be true or false", "optimise_order"};
    spec.optimise_order = body["optimise_order"].get<bool>();
  }
  if (body.contains("name")) {
    if (!body["name"].is_string()) return FieldError{"'name' must be a string", "name"};
    spec.name = body["name"].get<std::string>();
  }
  if (stored && (spec.name.empty() || spec.name.size() > 64))
    return FieldError{"a stored mission needs a 'name' of 1 to 64 characters", "name"};
  if (const auto errors = spec.validate(); !errors.empty())
    return FieldError{errors.front(), field_of(errors.front())};
  return std::nullopt;
}

std::optional<std::string> unknown_ring(const mission::MissionSpec& spec,
                                        const ServerContext& ctx) {
  for (const auto& name : spec.rings) {
    if (!ctx.robot.has_ring(name))  // the robot's site: taught rings included
      return "no ring named '" + name + "' on site '" + ctx.info.site.name + "'";
  }
  return std::nullopt;
}

}  // namespace we::server
