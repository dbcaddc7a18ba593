#include "server/api/site_handler.hpp"

#include <charconv>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "db/site_repository.hpp"
#include "robot/common/checks.hpp"
#include "robot/mission/schedule.hpp"
#include "server/api/command_route.hpp"
#include "server/api/json_codec.hpp"
#include "server/api/router.hpp"
#include "server/api/schedule_service.hpp"

namespace we::server {

namespace {

using nlohmann::json;

constexpr std::string_view kSites = "/api/v1/sites";

// /api/v1/sites[/{id}[/zones | /rings/{name}]], as the route table matched it.
struct Target {
  std::int64_t id = 0;  ///< 0: the collection
  std::string part;     ///< "", "zones" or "rings"
  std::string ring;     ///< percent-decoded
  bool bad_ring = false;
};

// A path segment's %XX escapes decoded; nullopt for a malformed one.
std::optional<std::string> percent_decode(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    unsigned value = 0;
    if (i + 2 >= s.size()) return std::nullopt;
    const auto r = std::from_chars(s.data() + i + 1, s.data() + i + 3, value, 16);
    if (r.ec != std::errc() || r.ptr != s.data() + i + 3) return std::nullopt;
    out += static_cast<char>(value);
    i += 2;
  }
  return out;
}

Target target_of(std::string_view path) {
  Target t;
  if (path.size() == kSites.size()) return t;
  std::string_view rest = path.substr(kSites.size() + 1);
  const auto slash = rest.find('/');
  const std::string_view id = rest.substr(0, slash);
  std::from_chars(id.data(), id.data() + id.size(), t.id);  // digits: the table checked
  if (slash == std::string_view::npos) return t;
  rest.remove_prefix(slash + 1);
  const auto next = rest.find('/');
  t.part = std::string(rest.substr(0, next));
  if (next != std::string_view::npos) {
    const auto name = percent_decode(rest.substr(next + 1));
    t.bad_ring = !name || name->empty() || name->size() > 64;
    if (name) t.ring = *name;
  }
  return t;
}

json datum_json(const geometry::Wgs84& d) {
  return {{"lat_deg", d.lat_deg}, {"lon_deg", d.lon_deg}, {"alt_m", d.alt_m}};
}

json ring_json(const site::Ring& r, const geometry::LocalTangentPlane& ltp) {
  const auto geo = ltp.to_wgs84(geometry::Vec3(r.p_map.x(), r.p_map.y(), 0.0));
  return {{"name", r.name},
          {"x_m", r.p_map.x()},
          {"y_m", r.p_map.y()},
          {"lat_deg", geo.lat_deg},
          {"lon_deg", geo.lon_deg},
          {"collar_height_m", r.collar_height_m},
          {"inner_diameter_m", r.inner_diameter_m},
          {"tilt_rad", r.tilt_rad}};
}

json site_json(const site::Site& s, std::int64_t id, bool robot, const std::string& updated_utc) {
  const geometry::LocalTangentPlane ltp(s.datum);
  json rings = json::array();
  for (const auto& r : s.rings) rings.push_back(ring_json(r, ltp));
  return {{"id", id},
          {"name", s.name},
          {"robot", robot},
          {"datum", datum_json(s.datum)},
          {"time_zone", s.time_zone},
          {"rings", rings},
          {"zones", zones_to_geojson(s)},
          {"updated_utc", updated_utc}};
}

json summary_json(const db::SiteSummary& s, bool robot) {
  return {{"id", s.id},
          {"name", s.name},
          {"robot", robot},
          {"datum", datum_json(s.datum)},
          {"time_zone", s.time_zone},
          {"rings", s.rings},
          {"zones", s.zones},
          {"updated_utc", s.updated_utc}};
}

// {"datum": {"lat_deg", "lon_deg", "alt_m"}, "time_zone"} over `site`;
// `create` also reads "name" and needs the datum.
std::optional<BodyFault> site_from_json(const json& body, site::Site& site, bool create) {
  if (body.is_discarded() || !body.is_object())
    return BodyFault{std::string("body must be a JSON object: {") + (create ? "\"name\", " : "") +
                         "\"datum\": {\"lat_deg\", \"lon_deg\", \"alt_m\"}, \"time_zone\"}",
                     ""};
  const auto extra = create ? unknown_member(body, {"name", "datum", "time_zone"})
                            : unknown_member(body, {"datum", "time_zone"});
  if (!extra.empty()) return BodyFault{"unknown member '" + extra + "'", extra};
  if (create) {
    if (!body.contains("name") || !body["name"].is_string() ||
        body["name"].get<std::string>().empty() || body["name"].get<std::string>().size() > 64)
      return BodyFault{"'name' must be a string of 1 to 64 characters", "name"};
    site.name = body["name"].get<std::string>();
    if (!body.contains("datum")) return BodyFault{"a new site needs its 'datum'", "datum"};
  }
  if (body.contains("datum")) {
    const auto& d = body["datum"];
    if (!d.is_object())
      return BodyFault{"'datum' must be {\"lat_deg\", \"lon_deg\", \"alt_m\"}", "datum"};
    if (auto e = unknown_member(d, {"lat_deg", "lon_deg", "alt_m"}, "datum."); !e.empty())
      return BodyFault{"unknown member '" + e + "'", e};
    for (const auto& [key, out, lo, hi] :
         {std::tuple{"lat_deg", &site.datum.lat_deg, -90.0, 90.0},
          std::tuple{"lon_deg", &site.datum.lon_deg, -180.0, 180.0},
          std::tuple{"alt_m", &site.datum.alt_m, -500.0, 9000.0}}) {
      const std::string f = std::string("datum.") + key;
      if (!d.contains(key)) {
        if (std::string_view(key) == "alt_m") continue;
        return BodyFault{"'" + f + "' is missing", f};
      }
      if (!d[key].is_number() || !(d[key].get<double>() >= lo && d[key].get<double>() <= hi))
        return BodyFault{"'" + f + "' must be a number within [" + common::format_value(lo) + ", " +
                             common::format_value(hi) + "]",
                         f};
      *out = d[key].get<double>();
    }
  }
  if (body.contains("time_zone")) {
    if (!body["time_zone"].is_string() ||
        !mission::is_known_time_zone(body["time_zone"].get<std::string>()))
      return BodyFault{
          "'time_zone' must be an IANA time zone this system knows, e.g. "
          "\"Europe/Copenhagen\"",
          "time_zone"};
    site.time_zone = body["time_zone"].get<std::string>();
  }
  return std::nullopt;
}

// A ring body over `ring` (its name set): where, by {"x_m", "y_m"} in map
// metres or {"lat_deg", "lon_deg"} through the site's datum, and its size.
std::optional<BodyFault> ring_from_json(const json& body, const geometry::LocalTangentPlane& ltp,
                                        site::Ring& ring) {
  const char* shape =
      "body must be {\"x_m\", \"y_m\"} or {\"lat_deg\", \"lon_deg\"}, with optional "
      "\"collar_height_m\", \"inner_diameter_m\" and \"tilt_rad\"";
  if (body.is_discarded() || !body.is_object()) return BodyFault{shape, ""};
  if (auto e = unknown_member(body, {"x_m", "y_m", "lat_deg", "lon_deg", "collar_height_m",
                                     "inner_diameter_m", "tilt_rad"});
      !e.empty())
    return BodyFault{"unknown member '" + e + "'", e};
  auto number = [&](const char* key, double* out) -> std::optional<BodyFault> {
    if (!body.contains(key)) return std::nullopt;
    if (!body[key].is_number() || !std::isfinite(body[key].get<double>()))
      return BodyFault{std::string("'") + key + "' must be a finite number", key};
    *out = body[key].get<double>();
    return std::nullopt;
  };
  const bool map = body.contains("x_m") || body.contains("y_m");
  const bool geo = body.contains("lat_deg") || body.contains("lon_deg");
  if (map == geo) return BodyFault{shape, map ? "lat_deg" : "x_m"};
  if (map) {
    if (!body.contains("x_m") || !body.contains("y_m")) return BodyFault{shape, "x_m"};
    double x = 0.0, y = 0.0;
    if (auto bad = number("x_m", &x)) return bad;
    if (auto bad = number("y_m", &y)) return bad;
    ring.p_map = {x, y};
  } else {
    if (!body.contains("lat_deg") || !body.contains("lon_deg")) return BodyFault{shape, "lat_deg"};
    geometry::Wgs84 g;
    if (auto bad = number("lat_deg", &g.lat_deg)) return bad;
    if (auto bad = number("lon_deg", &g.lon_deg)) return bad;
    if (!(g.lat_deg >= -90.0 && g.lat_deg <= 90.0 && g.lon_deg >= -180.0 && g.lon_deg <= 180.0))
      return BodyFault{"latitude within [-90, 90], longitude within [-180, 180] degrees",
                       "lat_deg"};
    g.alt_m = ltp.datum().alt_m;
    ring.p_map = ltp.to_map(g).head<2>();
  }
  if (auto bad = number("collar_height_m", &ring.collar_height_m)) return bad;
  if (auto bad = number("inner_diameter_m", &ring.inner_diameter_m)) return bad;
  if (auto bad = number("tilt_rad", &ring.tilt_rad)) return bad;
  return std::nullopt;
}

}  // namespace

bool is_site_route(const Request& req) {
  const auto path = path_of(req);
  return path == kSites || path.starts_with("/api/v1/sites/");
}

void handle_site(const Request& req, ServerContext& ctx, const net::any_io_executor& ex,
                 std::function<void(Reply)> reply) {
  const unsigned version = req.version();
  const bool keep_alive = req.keep_alive();
  const Answers a{version, keep_alive};
  const Target t = target_of(path_of(req));
  if (t.bad_ring)
    return reply(a.error(http::status::not_found,
                         "a ring's name in the path is 1 to 64 characters, %-escaped"));
  const auto method = req.method();
  const bool get = method == http::verb::get || method == http::verb::head;
  const bool has_body = method == http::verb::post || method == http::verb::put;
  const json body =
      has_body ? json::parse(req.body().empty() ? std::string("null") : req.body(), nullptr, false)
               : json();
  if (!has_body) {
    if (const auto bad = refuse_body(req.body()))
      return reply(a.error(http::status::bad_request, bad->message, bad->field));
  }
  if (ctx.info.schedules == nullptr)
    return reply(a.error(http::status::service_unavailable, "this server has no store"));

  const std::string robot_site = ctx.info.site_name;
  const CommandReplyTo to{version, keep_alive, ctx.robot, ctx.params.command_reply_timeout_s, ex};
  runtime::RobotHandle robot = ctx.robot;
  auto job = [=](ScheduleService::Store* store, const std::string& open_error) {
    if (store == nullptr)
      return reply(a.error(http::status::service_unavailable, "database: " + open_error));
    try {
      db::SiteRepository sites(store->db);
      if (t.id == 0 && get) {
        json list = json::array();
        for (const auto& s : sites.list()) list.push_back(summary_json(s, s.name == robot_site));
        return reply(a.ok(http::status::ok, {{"sites", list}}));
      }
      if (t.id == 0) {  // POST: a new site
        site::Site s;
        if (auto bad = site_from_json(body, s, true))
          return reply(a.error(http::status::bad_request, bad->message, bad->field));
        const auto id = sites.create(s.name, s.datum, s.time_zone);
        if (!id)
          return reply(
              a.error(http::status::conflict, "a site named '" + s.name + "' exists", "name"));
        return reply(a.ok(http::status::created, site_json(s, *id, false, "")));
      }
      const auto name = sites.name_of(t.id);
      if (!name)
        return reply(a.error(http::status::not_found, "no site with id " + std::to_string(t.id)));
      const bool robots = *name == robot_site;
      const auto updated_of = [&] {
        for (const auto& s : sites.list())
          if (s.id == t.id) return s.updated_utc;
        return std::string();
      };
      const std::string updated = updated_of();
      // The robot's site as the robot has it now (an edit it accepted may
      // not be committed yet); another's as stored.
      const auto live = robots ? robot.site() : nullptr;
      if (robots && !live)
        return reply(a.error(http::status::service_unavailable, "the robot has no site yet"));
      const std::optional<site::Site> stored =
          robots ? std::optional<site::Site>(*live) : sites.load(*name);
      const site::Site& site = *stored;

      if (t.part.empty()) {
        if (get) return reply(a.ok(http::status::ok, site_json(site, t.id, robots, updated)));
        site::Site edited = site;
        if (method == http::verb::put) {
          if (auto bad = site_from_json(body, edited, false))
            return reply(a.error(http::status::bad_request, bad->message, bad->field));
        }
        if (robots)
          return reply(a.error(http::status::conflict,
                               "site '" + *name +
                                   "' is the robot's: its datum frames every ring and pose, and "
                                   "the robot works on it (edit its site file and restart)"));
        if (method == http::verb::delete_) {
          const auto d = sites.dependents(t.id);
          if (d.missions > 0 || d.visits > 0)
            return reply(a.error(http::status::conflict,
                                 "site '" + *name + "' has " + std::to_string(d.missions) +
                                     " mission(s) and " + std::to_string(d.visits) +
                                     " ring visit(s) with their samples; delete the missions "
                                     "first (measurements are never deleted)"));
          sites.remove(t.id);
          return reply(a.ok(http::status::ok, {{"deleted", t.id}}));
        }
        sites.update(t.id, edited.datum, edited.time_zone);
        return reply(a.ok(http::status::ok, site_json(edited, t.id, false, updated_of())));
      }

      if (t.part == "zones" && get) {
        auto res = a.ok(http::status::ok, zones_to_geojson(site));
        res.set(http::field::content_type, "application/geo+json");
        return reply(std::move(res));
      }
      const geometry::LocalTangentPlane ltp(site.datum);
      runtime::EditSite edit;
      if (t.part == "zones") {
        edit.action = runtime::EditSite::Action::kReplaceZones;
        std::string field;
        if (auto why = zones_from_geojson(body, ltp, edit.zones, field); !why.empty())
          return reply(a.error(http::status::bad_request, why, field));
      } else if (method == http::verb::put) {
        edit.action = runtime::EditSite::Action::kPutRing;
        edit.ring.name = t.ring;
        if (const auto* known = site.find_ring(t.ring)) edit.ring = *known;
        if (auto bad = ring_from_json(body, ltp, edit.ring))
          return reply(a.error(http::status::bad_request, bad->message, bad->field));
      } else {
        edit.action = runtime::EditSite::Action::kRetireRing;
        edit.ring.name = t.ring;
        if (site.find_ring(t.ring) == nullptr)
          return reply(a.error(http::status::not_found,
                               "site '" + *name + "' has no ring named '" + t.ring + "'"));
      }
      json extra{{"site", t.id}};
      if (edit.action == runtime::EditSite::Action::kPutRing)
        extra["ring"] = ring_json(edit.ring, ltp);
      if (edit.action == runtime::EditSite::Action::kRetireRing) extra["retired"] = t.ring;
      if (edit.action == runtime::EditSite::Action::kReplaceZones)
        extra["zones"] = edit.zones.size();
      if (robots) return post_command(PreparedCommand{edit, extra}, to, reply);

      // Another site: checked as the robot checks its own, then stored.
      site::Site edited = site;
      runtime::apply_site_edit(edit, edited);  // a retired ring was found above
      if (auto errors = edited.validate(); !errors.empty())
        return reply(a.error(http::status::bad_request, common::join_errors("site", errors)));
      if (edit.action == runtime::EditSite::Action::kPutRing) sites.put_ring(*name, edit.ring);
      if (edit.action == runtime::EditSite::Action::kRetireRing) sites.retire_ring(*name, t.ring);
      if (edit.action == runtime::EditSite::Action::kReplaceZones)
        sites.replace_zones(*name, edit.zones);
      extra["outcome"] = "stored";
      return reply(a.ok(http::status::ok, extra));
    } catch (const db::DbError& e) {
      return reply(a.error(http::status::internal_server_error, e.what()));
    }
  };
  if (!ctx.info.schedules->submit(std::move(job)))
    reply(a.error(http::status::service_unavailable, "the store is busy; try again in a moment"));
}

}  // namespace we::server
