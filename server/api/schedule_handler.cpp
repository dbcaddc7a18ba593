#include "server/api/schedule_handler.hpp"

#include <charconv>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "db/mission_repository.hpp"
#include "db/schedule_repository.hpp"
#include "server/api/command_route.hpp"
#include "server/api/history_handler.hpp"
#include "server/api/mission_handler.hpp"
#include "server/api/router.hpp"
#include "server/api/schedule_service.hpp"

namespace we::server {

namespace {

using mission::UnixSeconds;
using nlohmann::json;

constexpr std::string_view kMissions = "/api/v1/missions";
constexpr std::string_view kSchedules = "/api/v1/schedules";

// "/api/v1/schedules/12/next" under kSchedules -> {12, "next"}; id 0 when
// the path is the collection, -1 when the id is not a positive integer.
struct Target {
  std::int64_t id = 0;
  std::string action;
};
Target target_of(std::string_view path, std::string_view base) {
  Target t;
  if (path.size() == base.size()) return t;
  std::string_view rest = path.substr(base.size() + 1);
  const auto slash = rest.find('/');
  const std::string_view id = rest.substr(0, slash);
  if (slash != std::string_view::npos) t.action = std::string(rest.substr(slash + 1));
  const auto r = std::from_chars(id.data(), id.data() + id.size(), t.id);
  if (r.ec != std::errc() || r.ptr != id.data() + id.size() || t.id < 1) t.id = -1;
  return t;
}

json mission_json(const db::MissionRow& m) {
  return {{"id", m.id},
          {"name", m.spec.name},
          {"site", m.spec.site},
          {"rings", m.spec.rings},
          {"closure_s", m.spec.closure_s},
          {"dead_band_s", m.spec.dead_band_s},
          {"retries_per_ring", m.spec.retries_per_ring},
          {"on_ring_failure", mission::to_string(m.spec.on_ring_failure)},
          {"return_to_start", m.spec.return_to_start},
          {"optimise_order", m.spec.optimise_order},
          {"created_utc", m.created_utc},
          {"updated_utc", m.updated_utc.empty() ? json(nullptr) : json(m.updated_utc)}};
}

json time_json(UnixSeconds t, const std::string& zone) {
  return {{"utc", mission::format_utc(t)}, {"local", mission::format_local(t, zone)}};
}

json schedule_json(const db::ScheduleRow& r, UnixSeconds now) {
  const auto& s = r.spec;
  json j = {{"id", r.id},
            {"name", s.name},
            {"mission_id", s.mission_id},
            {"mission", r.mission_name},
            {"site", r.site},
            {"time_zone", s.time_zone},
            {"kind", mission::to_string(s.kind)},
            {"catch_up", mission::to_string(s.catch_up)},
            {"late_grace_s", s.late_grace_s},
            {"enabled", s.enabled},
            {"last_due_utc", mission::format_utc(r.last_due_utc_s)},
            {"created_utc", r.created_utc},
            {"updated_utc", r.updated_utc}};
  if (s.kind == mission::ScheduleKind::kInterval) {
    j["anchor"] = time_json(s.anchor_utc_s, s.time_zone);
    j["every_s"] = s.every_s;
  } else {
    j["cron"] = s.cron;
  }
  j["window"] = s.window ? json{{"start", mission::format_time_of_day(s.window->start_min)},
                                {"end", mission::format_time_of_day(s.window->end_min)}}
                         : json(nullptr);
  j["end"] = s.end_utc_s ? time_json(*s.end_utc_s, s.time_zone) : json(nullptr);
  json next = json::array();
  if (s.enabled) {
    try {
      for (const auto t : mission::ScheduleRule(s).next_n(std::max(now, r.last_due_utc_s), 3))
        next.push_back(time_json(t, s.time_zone));
    } catch (const std::invalid_argument&) {
      // A stored rule this tzdata cannot read: no next runs to show.
    }
  }
  j["next_runs"] = std::move(next);
  return j;
}

json firing_json(const db::FiringRow& f) {
  return {{"id", f.id},
          {"due_utc", mission::format_utc(f.due_utc_s)},
          {"decided_utc", f.decided_utc},
          {"outcome", f.outcome},
          {"missed", f.missed},
          {"run_key", f.run_key.empty() ? json(nullptr) : json(f.run_key)},
          {"message", f.message}};
}

std::string unknown_schedule_member(const json& body) {
  return unknown_member(body, {"name", "mission_id", "kind", "anchor", "every_s", "cron", "window",
                               "catch_up", "late_grace_s", "end", "enabled"});
}

// A schedule body over `s` (which holds the mission's zone once known).
// The zone is needed for local times, so it is read in two steps: the
// mission id first (by the caller), then the rest.
// Members are checked first (unknown_schedule_member), before the mission.
std::optional<FieldError> schedule_from_json(const json& body, mission::ScheduleSpec& s) {
  if (!body.contains("name") || !body["name"].is_string())
    return FieldError{"'name' must be a string of 1 to 64 characters", "name"};
  s.name = body["name"].get<std::string>();
  if (!body.contains("kind") || !body["kind"].is_string() ||
      !mission::parse_schedule_kind(body["kind"].get<std::string>()))
    return FieldError{"'kind' must be \"interval\" or \"cron\"", "kind"};
  s.kind = *mission::parse_schedule_kind(body["kind"].get<std::string>());
  auto time_of = [&](const char* key, UnixSeconds& out) -> std::optional<FieldError> {
    if (!body[key].is_string())
      return FieldError{std::string("'") + key + "' must be a time string", key};
    std::string why;
    const auto t = mission::parse_time(body[key].get<std::string>(), s.time_zone, &why);
    if (!t) return FieldError{std::string("'") + key + "': " + why, key};
    out = *t;
    return std::nullopt;
  };
  if (s.kind == mission::ScheduleKind::kInterval) {
    if (body.contains("cron")) return FieldError{"'cron' is for kind \"cron\"", "cron"};
    if (!body.contains("anchor"))
      return FieldError{"an interval needs an 'anchor' (its first run)", "anchor"};
    if (auto bad = time_of("anchor", s.anchor_utc_s)) return bad;
    if (!body.contains("every_s") || !body["every_s"].is_number_integer())
      return FieldError{"'every_s' must be an integer number of seconds", "every_s"};
    s.every_s = body["every_s"].get<std::int64_t>();
  } else {
    if (body.contains("anchor") || body.contains("every_s"))
      return FieldError{"'anchor' and 'every_s' are for kind \"interval\"",
                        body.contains("anchor") ? "anchor" : "every_s"};
    if (!body.contains("cron") || !body["cron"].is_string())
      return FieldError{"'cron' must be a rule \"minute hour day-of-month month day-of-week\"",
                        "cron"};
    s.cron = body["cron"].get<std::string>();
  }
  if (body.contains("window") && !body["window"].is_null()) {
    const auto& w = body["window"];
    const char* shape = "'window' must be {\"start\": \"HH:MM\", \"end\": \"HH:MM\"} (local)";
    if (!w.is_object()) return FieldError{shape, "window"};
    if (auto extra = unknown_member(w, {"start", "end"}, "window"); !extra.empty())
      return FieldError{"unknown member '" + extra + "'", extra};
    std::optional<int> a, b;
    if (w.contains("start") && w["start"].is_string())
      a = mission::parse_time_of_day(w["start"].get<std::string>());
    if (w.contains("end") && w["end"].is_string())
      b = mission::parse_time_of_day(w["end"].get<std::string>());
    if (!a) return FieldError{shape, "window.start"};
    if (!b) return FieldError{shape, "window.end"};
    s.window = mission::LocalWindow{*a, *b};
  }
  if (body.contains("catch_up")) {
    const auto p = body["catch_up"].is_string()
                       ? mission::parse_catch_up(body["catch_up"].get<std::string>())
                       : std::nullopt;
    if (!p) return FieldError{"'catch_up' must be \"skip\" or \"run_once\"", "catch_up"};
    s.catch_up = *p;
  }
  if (body.contains("late_grace_s")) {
    if (!body["late_grace_s"].is_number())
      return FieldError{"'late_grace_s' must be a number [s]", "late_grace_s"};
    s.late_grace_s = body["late_grace_s"].get<double>();
  }
  if (body.contains("end") && !body["end"].is_null()) {
    UnixSeconds end = 0;
    if (auto bad = time_of("end", end)) return bad;
    s.end_utc_s = end;
  }
  if (body.contains("enabled")) {
    if (!body["enabled"].is_boolean())
      return FieldError{"'enabled' must be true or false", "enabled"};
    s.enabled = body["enabled"].get<bool>();
  }
  if (const auto errors = s.validate(); !errors.empty()) {
    const auto& e = errors.front();
    return FieldError{e, e.substr(0, e.find(':'))};
  }
  return std::nullopt;
}

http::status status_of(db::StoreStatus s) {
  switch (s) {
    case db::StoreStatus::kOk:
      return http::status::ok;
    case db::StoreStatus::kNotFound:
      return http::status::not_found;
    case db::StoreStatus::kNameTaken:
    case db::StoreStatus::kInUse:
      return http::status::conflict;
    case db::StoreStatus::kInvalid:
      return http::status::bad_request;
  }
  return http::status::internal_server_error;
}

}  // namespace

bool is_store_route(const Request& req) {
  const auto path = path_of(req);
  if (path == "/api/v1/missions/run" || path == "/api/v1/missions/pause" ||
      path == "/api/v1/missions/resume" || path == "/api/v1/missions/abort")
    return false;  // the robot's mission commands (mission_handler.hpp)
  return path == kMissions || path.starts_with("/api/v1/missions/") || path == kSchedules ||
         path.starts_with("/api/v1/schedules/");
}

void handle_store(const Request& req, ServerContext& ctx, const net::any_io_executor& ex,
                  std::function<void(Reply)> reply) {
  const unsigned version = req.version();
  const bool keep_alive = req.keep_alive();
  const Answers a{version, keep_alive};
  const std::string path(path_of(req));
  const bool schedules = path.starts_with(kSchedules);
  const Target t = target_of(path, schedules ? kSchedules : kMissions);
  const auto method = req.method();
  const bool get = method == http::verb::get || method == http::verb::head;
  auto not_allowed = [&](const char* allow) { return reply(method_not_allowed(req, allow)); };
  if (t.id < 0)
    return reply(a.error(http::status::not_found,
                         "no such " + std::string(schedules ? "schedule" : "mission") + " in '" +
                             path + "': an id is a positive integer"));
  // Which method each route takes.
  if (t.id == 0 && !get && method != http::verb::post) return not_allowed("GET, HEAD, POST");
  if (t.id > 0 && t.action.empty() && !get && method != http::verb::put &&
      method != http::verb::delete_)
    return not_allowed("GET, HEAD, PUT, DELETE");
  const bool post_action =
      !schedules ? t.action == "run" : (t.action == "enable" || t.action == "disable");
  const bool get_action = schedules && (t.action == "next" || t.action == "firings");
  if (!t.action.empty() && !post_action && !get_action)
    return reply(a.error(http::status::not_found, "no such endpoint: " + path));
  if (post_action && method != http::verb::post) return not_allowed("POST");
  if (post_action) {
    if (const auto bad = refuse_body(req.body()))
      return reply(a.error(http::status::bad_request, bad->message, bad->field));
  }
  if (get_action && !get) return not_allowed("GET, HEAD");

  std::string why;
  const auto query = parse_query(to_std(req.target()), &why);
  if (!query) return reply(a.error(http::status::bad_request, why));
  int count = 10;
  for (const auto& [key, value] : *query) {
    const bool takes = get_action && key == (t.action == "next" ? "count" : "limit");
    int n = 0;
    const auto r = std::from_chars(value.data(), value.data() + value.size(), n);
    if (!takes)
      return reply(
          a.error(http::status::bad_request, "unknown query parameter '" + key + "'", key));
    if (r.ec != std::errc() || r.ptr != value.data() + value.size() || n < 1 || n > 100)
      return reply(a.error(http::status::bad_request,
                           "'" + key + "' must be an integer within [1, 100] (got '" + value + "')",
                           key));
    count = n;
  }

  if (ctx.info.schedules == nullptr)
    return reply(a.error(http::status::service_unavailable, "this server has no scheduler"));
  const std::string body_text = req.body();
  const std::string robot_site = ctx.info.site.name;
  const double default_closure_s = ctx.info.default_closure_s;
  const double default_dead_band_s = ctx.info.default_dead_band_s;
  runtime::RobotHandle robot = ctx.robot;
  const CommandReplyTo to{version, keep_alive, ctx.robot, ctx.params.command_reply_timeout_s, ex};
  auto job = [=](ScheduleService::Store* store, const std::string& open_error) {
    if (store == nullptr)
      return reply(a.error(http::status::service_unavailable, "database: " + open_error));
    try {
      db::MissionRepository missions(store->db);
      db::ScheduleRepository repo(store->db);
      const auto body =
          method == http::verb::post || method == http::verb::put
              ? json::parse(body_text.empty() ? std::string("null") : body_text, nullptr, false)
              : json();
      if (!schedules) {
        if (t.id == 0 && get) {
          json list = json::array();
          for (const auto& m : missions.list()) list.push_back(mission_json(m));
          return reply(a.ok(http::status::ok, {{"missions", list}}));
        }
        if (t.id == 0 || method == http::verb::put) {
          mission::MissionSpec spec;
          spec.closure_s = default_closure_s;
          spec.dead_band_s = default_dead_band_s;
          if (const auto bad = mission_spec_from_json(body, spec, true))
            return reply(a.error(http::status::bad_request, bad->message, bad->field));
          for (const auto& ring : spec.rings)
            if (!robot.has_ring(ring))
              return reply(a.error(http::status::not_found,
                                   "no ring named '" + ring + "' on site '" + robot_site + "'",
                                   "rings"));
          spec.site = robot_site;
          const auto r = t.id == 0 ? missions.add(spec) : missions.update(t.id, spec);
          if (!r.ok()) return reply(a.error(status_of(r.status), r.message));
          store->changed();
          return reply(a.ok(t.id == 0 ? http::status::created : http::status::ok,
                            mission_json(*missions.find(r.id))));
        }
        const auto m = missions.find(t.id);
        if (!m)
          return reply(
              a.error(http::status::not_found, "no mission with id " + std::to_string(t.id)));
        if (get) return reply(a.ok(http::status::ok, mission_json(*m)));
        if (method == http::verb::delete_) {
          const auto r = missions.remove(t.id);
          if (!r.ok()) return reply(a.error(status_of(r.status), r.message));
          store->changed();
          return reply(a.ok(http::status::ok, {{"deleted", t.id}}));
        }
        // POST .../run: the stored mission, now.
        if (m->spec.site != robot_site)
          return reply(a.error(http::status::conflict,
                               "mission " + std::to_string(t.id) + " is for site '" + m->spec.site +
                                   "'; the robot is on '" + robot_site + "'"));
        for (const auto& ring : m->spec.rings)
          if (!robot.has_ring(ring))
            return reply(a.error(http::status::conflict,
                                 "mission " + std::to_string(t.id) + " names ring '" + ring +
                                     "', which site '" + robot_site + "' no longer has"));
        return post_command(PreparedCommand{runtime::StartMission{m->spec}, {{"mission_id", t.id}}},
                            to, reply);
      }

      // Schedules.
      if (t.id == 0 && get) {
        json list = json::array();
        for (const auto& s : repo.list()) list.push_back(schedule_json(s, store->now));
        return reply(a.ok(http::status::ok, {{"schedules", list}}));
      }
      if (t.id == 0 || method == http::verb::put) {
        if (body.is_discarded() || !body.is_object())
          return reply(a.error(http::status::bad_request,
                               "body must be a JSON object with name, mission_id, kind and the "
                               "rule (anchor and every_s, or cron)"));
        if (const auto extra = unknown_schedule_member(body); !extra.empty())
          return reply(a.error(http::status::bad_request, "unknown member '" + extra + "'", extra));
        if (!body.contains("mission_id") || !body["mission_id"].is_number_integer())
          return reply(a.error(http::status::bad_request,
                               "'mission_id' must be the id of a stored mission", "mission_id"));
        mission::ScheduleSpec spec;
        spec.mission_id = body["mission_id"].get<std::int64_t>();
        const auto m = missions.find(spec.mission_id);
        if (!m)
          return reply(a.error(http::status::not_found,
                               "no mission with id " + std::to_string(spec.mission_id),
                               "mission_id"));
        // Local times are the mission's site's.
        spec.time_zone = repo.time_zone_of_mission(spec.mission_id).value_or("UTC");
        if (const auto bad = schedule_from_json(body, spec))
          return reply(a.error(http::status::bad_request, bad->message, bad->field));
        // A new or changed rule owes nothing from before now.
        const auto r = t.id == 0 ? repo.add(spec, store->now) : repo.update(t.id, spec, store->now);
        if (!r.ok()) return reply(a.error(status_of(r.status), r.message));
        store->changed();
        return reply(a.ok(t.id == 0 ? http::status::created : http::status::ok,
                          schedule_json(*repo.find(r.id), store->now)));
      }
      const auto s = repo.find(t.id);
      if (!s)
        return reply(
            a.error(http::status::not_found, "no schedule with id " + std::to_string(t.id)));
      if (t.action == "next") {
        json next = json::array();
        if (s->spec.enabled)
          for (const auto u : mission::ScheduleRule(s->spec).next_n(
                   std::max(store->now, s->last_due_utc_s), count))
            next.push_back(time_json(u, s->spec.time_zone));
        return reply(a.ok(http::status::ok, {{"schedule", s->id},
                                             {"time_zone", s->spec.time_zone},
                                             {"enabled", s->spec.enabled},
                                             {"next", next}}));
      }
      if (t.action == "firings") {
        json list = json::array();
        for (const auto& f : repo.firings(t.id, count)) list.push_back(firing_json(f));
        return reply(a.ok(http::status::ok, {{"schedule", s->id}, {"firings", list}}));
      }
      if (t.action == "enable" || t.action == "disable") {
        const auto r = repo.set_enabled(t.id, t.action == "enable", store->now);
        if (!r.ok()) return reply(a.error(status_of(r.status), r.message));
        store->changed();
        return reply(a.ok(http::status::ok, schedule_json(*repo.find(t.id), store->now)));
      }
      if (get) return reply(a.ok(http::status::ok, schedule_json(*s, store->now)));
      const auto r = repo.remove(t.id);
      if (!r.ok()) return reply(a.error(status_of(r.status), r.message));
      store->changed();
      return reply(a.ok(http::status::ok, {{"deleted", t.id}}));
    } catch (const db::DbError& e) {
      return reply(a.error(http::status::internal_server_error, e.what()));
    }
  };
  if (!ctx.info.schedules->submit(std::move(job)))
    reply(
        a.error(http::status::service_unavailable, "the scheduler is busy; try again in a moment"));
}

}  // namespace we::server
