#include "server/api/history_handler.hpp"

#include <cctype>
#include <charconv>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "db/database.hpp"
#include "db/dataset_export.hpp"
#include "db/history_reader.hpp"
#include "db/history_repository.hpp"
#include "server/api/router.hpp"

namespace we::server {

using nlohmann::json;

namespace {

constexpr std::string_view kRuns = "/api/v1/runs";
constexpr std::string_view kExports = "/api/v1/exports/";

struct ExportKind {
  const char* name;
  db::ExportFormat format;
  const char* content_type;
  const char* extension;
};
constexpr ExportKind kExportKinds[] = {
    {"csv", db::ExportFormat::kSamplesCsv, "text/csv; charset=utf-8", "samples.csv"},
    {"fluxes-csv", db::ExportFormat::kFluxesCsv, "text/csv; charset=utf-8", "fluxes.csv"},
    {"geojson", db::ExportFormat::kGeoJson, "application/geo+json", "rings.geojson"},
    {"json", db::ExportFormat::kRunJson, "application/json", "runs.json"},
};

/// "wetexplorer-<site|all>-<UTC time>-<what>": a name that sorts by time.
std::string export_file_name(const db::HistoryQuery& q, const char* extension) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  std::string site;
  for (char c : q.site.empty() ? std::string("all") : q.site)
    site += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return "wetexplorer-" + site + "-" + stamp + "-" + extension;
}

json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json run_json(const db::RunRow& r) {
  return {{"id", r.id},
          {"run_key", r.run_key},
          {"mission_id", r.mission_id ? json(*r.mission_id) : json(nullptr)},
          {"status", r.status},
          {"started_utc", r.started_utc},
          {"ended_utc", r.ended_utc.empty() ? json(nullptr) : json(r.ended_utc)},
          {"message", r.message},
          {"visits", r.visits}};
}

json visit_json(const db::VisitRow& v) {
  return {{"id", v.id},
          {"visit", v.key},
          {"run_id", v.run_id},
          {"site", v.site},
          {"ring", v.ring},
          {"status", v.status},
          {"started_utc", v.started_utc},
          {"ended_utc", v.ended_utc.empty() ? json(nullptr) : json(v.ended_utc)},
          {"message", v.message},
          {"tcp_error_m", opt(v.tcp_error_m)},
          {"attempt", v.attempt ? json(*v.attempt) : json(nullptr)},
          {"targeting", v.targeting.empty() ? json(nullptr) : json(v.targeting)},
          {"staging_time_s", opt(v.staging_time_s)},
          {"sealed", v.sealed ? json(*v.sealed) : json(nullptr)},
          {"lat_deg", opt(v.lat_deg)},
          {"lon_deg", opt(v.lon_deg)},
          {"chamber",
           {{"area_m2", opt(v.area_m2)},
            {"volume_m3", opt(v.volume_m3)},
            {"pressure_pa", opt(v.pressure_pa)},
            {"temperature_k", opt(v.temperature_k)}}}};
}

json flux_json(const db::FluxRow& f) {
  return {{"id", f.id},
          {"visit_id", f.visit_id},
          {"gas", f.gas},
          {"model", f.model},
          {"flux", opt(f.flux)},
          {"units", f.units},
          {"se", opt(f.se)},
          {"r2", opt(f.r2)},
          {"rmse", opt(f.rmse)},
          {"p_value", opt(f.p_value)},
          {"aicc", opt(f.aicc)},
          {"mdf", opt(f.mdf)},
          {"g_factor", opt(f.g_factor)},
          {"kappa_max", opt(f.kappa_max)},
          {"n", f.n},
          {"best", f.best},
          {"flags", f.flags},
          {"window_start_s", opt(f.window_start_s)},
          {"window_end_s", opt(f.window_end_s)}};
}

json sample_json(const db::GasSampleRow& g) {
  return {{"id", g.id},
          {"visit_id", g.visit_id},
          {"analyzer", g.analyzer},
          {"t_s", g.t_s},
          {"wall_utc_s", g.wall_utc_s},
          {"co2_ppm", opt(g.co2_ppm)},
          {"ch4_ppb", opt(g.ch4_ppb)},
          {"n2o_ppb", opt(g.n2o_ppb)},
          {"h2o_ppm", opt(g.h2o_ppm)},
          {"cell_pressure_pa", opt(g.cell_pressure_pa)},
          {"cell_temperature_k", opt(g.cell_temperature_k)},
          {"diag", g.diag}};
}

json event_json(const db::EventRow& e) {
  return {{"seq", e.id},      {"t_s", e.t_s},   {"wall_utc_s", e.wall_utc_s},
          {"level", e.level}, {"kind", e.kind}, {"message", e.message}};
}

json pose_json(const db::PoseRow& p) {
  return {{"id", p.id},
          {"t_s", p.t_s},
          {"wall_utc_s", p.wall_utc_s},
          {"x_m", p.x_m},
          {"y_m", p.y_m},
          {"z_m", p.z_m},
          {"roll_rad", p.roll_rad},
          {"pitch_rad", p.pitch_rad},
          {"yaw_rad", p.yaw_rad},
          {"vx_mps", p.vx_mps},
          {"wz_rps", p.wz_rps},
          {"source", p.source}};
}

template <class Row, class ToJson>
json page_json(const db::Page<Row>& page, ToJson to_json) {
  json rows = json::array();
  for (const auto& r : page.rows) rows.push_back(to_json(r));
  return {{"rows", std::move(rows)},
          {"next_after", page.next_after ? json(*page.next_after) : json(nullptr)}};
}

bool parse_int(const std::string& text, std::int64_t& out) {
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, out);
  return !text.empty() && r.ec == std::errc() && r.ptr == end;
}

/// What the io thread checks before the job is queued.
struct Parsed {
  db::HistoryQuery query;
  std::string from, to;  // ISO, read on the reader thread
  std::int64_t since = 0;
  std::optional<std::int64_t> run_detail;  // /api/v1/runs/{id}
};

int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

namespace {

/// Streams the selection into a temporary file on the reader's thread; the
/// session sends it from disk and removes it (memory stays flat).
void export_to_file(db::Database& db, const ExportKind& kind, const db::HistoryQuery& query,
                    unsigned version, bool keep_alive, const std::function<void(Reply)>& reply) {
  auto problem = [&](http::status st, const std::string& message) {
    reply(problem_response(version, keep_alive, st, message));
  };
  std::random_device rd;
  const auto file = std::filesystem::temp_directory_path() /
                    ("wetexplorer-export-" + std::to_string(rd()) + std::to_string(rd()));
  db::ExportSummary summary;
  try {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out) return problem(http::status::internal_server_error, file.string() + ": cannot write");
    summary = db::export_dataset(db, kind.format, query, out);
  } catch (const db::ExportError& e) {
    std::error_code ignored;
    std::filesystem::remove(file, ignored);
    return problem(http::status::bad_request, e.what());
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(file, ignored);
    return problem(http::status::internal_server_error, e.what());
  }
  Response head{http::status::ok, version};
  head.set(http::field::server, "wetexplorer");
  head.set(http::field::content_type, kind.content_type);
  head.set(http::field::cache_control, "no-store");
  head.set(http::field::content_disposition,
           "attachment; filename=\"" + export_file_name(query, kind.extension) + "\"");
  head.set("X-Export-Rows", std::to_string(summary.rows));
  head.keep_alive(keep_alive);
  reply(FileReply{std::move(head), file, true});
}

}  // namespace

// Written here because Boost 1.74 (Debian 12) has no Boost.URL.
std::optional<std::map<std::string, std::string>> parse_query(std::string_view target,
                                                              std::string* error) {
  std::map<std::string, std::string> out;
  const auto q = target.find('?');
  if (q == std::string_view::npos) return out;
  std::string_view rest = target.substr(q + 1);
  auto decode = [&](std::string_view in, std::string& s) {
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (in[i] == '+') {
        s += ' ';
      } else if (in[i] == '%') {
        if (i + 2 >= in.size() || hex(in[i + 1]) < 0 || hex(in[i + 2]) < 0) return false;
        s += static_cast<char>(hex(in[i + 1]) * 16 + hex(in[i + 2]));
        i += 2;
      } else {
        s += in[i];
      }
    }
    return true;
  };
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    rest = amp == std::string_view::npos ? std::string_view() : rest.substr(amp + 1);
    if (pair.empty()) continue;
    const auto eq = pair.find('=');
    std::string key, value;
    if (!decode(pair.substr(0, eq), key) ||
        (eq != std::string_view::npos && !decode(pair.substr(eq + 1), value))) {
      *error = "malformed percent-encoding in '" + std::string(pair) + "'";
      return std::nullopt;
    }
    if (!out.emplace(key, value).second) {
      *error = "query parameter '" + key + "' is given twice";
      return std::nullopt;
    }
  }
  return out;
}

bool is_history_route(const Request& req) {
  const auto method = req.method();
  if (method != http::verb::get && method != http::verb::head) return false;
  const auto path = path_of(req);
  return path == kRuns || path.starts_with("/api/v1/runs/") || path.starts_with(kExports) ||
         path == "/api/v1/fluxes" || path == "/api/v1/samples" || path == "/api/v1/events" ||
         path == "/api/v1/poses";
}

void handle_history(const Request& req, ServerContext& ctx, std::function<void(Reply)> reply) {
  const unsigned version = req.version();
  const bool keep_alive = req.keep_alive();
  auto error = [version, keep_alive](http::status st, const std::string& message,
                                     const std::string& field = "") {
    return problem_response(version, keep_alive, st, message, field);
  };
  const std::string path(path_of(req));
  std::string why;
  const auto params = parse_query(to_std(req.target()), &why);
  if (!params) return reply(error(http::status::bad_request, why));

  Parsed p;
  std::set<std::string> allowed = {"site", "ring", "run", "from", "to", "after", "limit"};
  if (path == "/api/v1/events") allowed = {"since", "limit", "from", "to"};
  if (path == "/api/v1/poses") allowed = {"after", "limit", "from", "to"};
  const ExportKind* export_kind = nullptr;
  if (path.starts_with(kExports)) {
    const std::string name = path.substr(kExports.size());
    for (const auto& k : kExportKinds)
      if (name == k.name) export_kind = &k;
    if (export_kind == nullptr)
      return reply(error(http::status::not_found,
                         "no export format '" + name + "' (csv, fluxes-csv, geojson or json)"));
    allowed = {"site", "ring", "run", "from", "to"};
  }
  if (path.starts_with("/api/v1/runs/")) {
    allowed.clear();
    std::int64_t id = 0;
    if (!parse_int(path.substr(kRuns.size() + 1), id) || id < 1)
      return reply(error(http::status::not_found, "no run '" + path.substr(kRuns.size() + 1) +
                                                      "': a run id is a positive integer"));
    p.run_detail = id;
  }
  for (const auto& [key, value] : *params) {
    if (!allowed.count(key)) {
      std::string known;
      for (const auto& k : allowed) known += (known.empty() ? "" : ", ") + k;
      return reply(
          error(http::status::bad_request,
                "unknown query parameter '" + key + "'" +
                    (known.empty() ? " (this route takes none)" : " (known: " + known + ")"),
                key));
    }
    std::int64_t n = 0;
    const bool integer = parse_int(value, n);
    if (key == "site") {
      p.query.site = value;
    } else if (key == "ring") {
      p.query.ring = value;
    } else if (key == "from") {
      p.from = value;
    } else if (key == "to") {
      p.to = value;
    } else if (key == "run" || key == "after" || key == "since") {
      if (!integer || n < 0)
        return reply(error(http::status::bad_request,
                           "'" + key + "' must be a non-negative integer (got '" + value + "')",
                           key));
      if (key == "run")
        p.query.run = n;
      else if (key == "after")
        p.query.after_id = n;
      else
        p.since = n;
    } else if (key == "limit") {
      if (!integer || n < 1 || n > db::HistoryQuery::kMaxPage)
        return reply(error(http::status::bad_request,
                           "'limit' must be an integer within [1, " +
                               std::to_string(db::HistoryQuery::kMaxPage) + "] (got '" + value +
                               "')",
                           "limit"));
      p.query.limit = static_cast<int>(n);
    }
  }
  if (ctx.info.history == nullptr)
    return reply(error(http::status::service_unavailable, "this server has no database reader"));

  auto job = [p, path, reply, error, version, keep_alive, export_kind](
                 db::Database* db, const std::string& open_error) mutable {
    if (db == nullptr)
      return reply(
          error(http::status::service_unavailable, "the database cannot be read: " + open_error));
    for (auto [name, text, slot] : {std::tuple{"from", &p.from, &p.query.from_unix_s},
                                    std::tuple{"to", &p.to, &p.query.to_unix_s}}) {
      if (text->empty()) continue;
      *slot = db::parse_iso_utc(*db, *text);
      if (!*slot)
        return reply(error(http::status::bad_request,
                           std::string("'") + name + "' must be an ISO 8601 time (got '" + *text +
                               "'; e.g. 2026-06-01T00:00:00Z; a '+' offset must be sent as %2B)",
                           name));
    }
    if (export_kind != nullptr)
      return export_to_file(*db, *export_kind, p.query, version, keep_alive, reply);
    db::HistoryRepository history(*db);
    json body;
    try {
      if (p.run_detail) {
        const auto run = history.run(*p.run_detail);
        if (!run)
          return reply(
              error(http::status::not_found, "no run with id " + std::to_string(*p.run_detail)));
        db::HistoryQuery of_run;
        of_run.run = run->id;
        json visits = json::array();
        for (const auto& v : history.all_visits(of_run)) {
          json j = visit_json(v);
          j["fluxes"] = json::array();
          for (const auto& f : history.fluxes_of(v.id)) j["fluxes"].push_back(flux_json(f));
          visits.push_back(std::move(j));
        }
        body = run_json(*run);
        body["visits"] = std::move(visits);
      } else if (path == kRuns) {
        body = page_json(history.runs(p.query), run_json);
      } else if (path == "/api/v1/fluxes") {
        body = page_json(history.fluxes(p.query), flux_json);
      } else if (path == "/api/v1/samples") {
        body = page_json(history.gas_samples(p.query), sample_json);
      } else if (path == "/api/v1/poses") {
        body = page_json(history.poses(p.query), pose_json);
      } else {
        body = page_json(history.events(p.since, p.query.limit, p.query), event_json);
      }
    } catch (const db::DbError& e) {
      return reply(error(http::status::internal_server_error, e.what()));
    }
    reply(json_response(version, keep_alive, http::status::ok, body));
  };
  if (!ctx.info.history->submit(std::move(job)))
    reply(error(http::status::service_unavailable,
                "the database reader is busy; try again in a moment"));
}

}  // namespace we::server
