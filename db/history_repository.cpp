#include "db/history_repository.hpp"

#include <stdexcept>

namespace we::db {

namespace {

// Every list binds the same parameters: ?1 site, ?2 ring, ?3 run, ?4 from,
// ?5 to (Unix s), ?6 the keyset cursor, ?7 the page size + 1 (one more row
// than asked says whether there is a next page; -1: no limit).
constexpr const char* kJoinVisit =
    " JOIN ring_visits v ON x.visit_id = v.id JOIN rings r ON v.ring_id = r.id "
    "JOIN sites s ON r.site_id = s.id ";
constexpr const char* kWhereVisit =
    "(?1 IS NULL OR s.name = ?1) AND (?2 IS NULL OR r.name = ?2) AND (?3 IS NULL OR v.run_id = "
    "?3) ";
/// SQL for `column >= ?4 AND column < ?5` (each when bound), with an ISO
/// text column read as Unix seconds.
std::string time_window(const std::string& column, bool iso_text) {
  const std::string t = iso_text ? "((julianday(" + column + ") - 2440587.5) * 86400.0)" : column;
  return "AND (?4 IS NULL OR " + t + " >= ?4) AND (?5 IS NULL OR " + t + " < ?5) ";
}

void bind_query(Statement& st, const HistoryQuery& q, bool paged) {
  st.bind_or_null(1, q.site).bind_or_null(2, q.ring).bind(3, q.run);
  st.bind(4, q.from_unix_s).bind(5, q.to_unix_s).bind(6, q.after_id);
  st.bind(7, paged ? q.limit + 1 : -1);
}

void check_limit(int limit) {
  if (limit < 1 || limit > HistoryQuery::kMaxPage)
    throw std::invalid_argument("history: limit must be within [1, " +
                                std::to_string(HistoryQuery::kMaxPage) + "] (got " +
                                std::to_string(limit) + ")");
}

/// Steps `st` into a page of rows read by `read`.
template <class Row, class Read>
Page<Row> collect(Statement& st, int limit, bool paged, Read read) {
  Page<Row> page;
  while (st.step()) {
    if (paged && static_cast<int>(page.rows.size()) == limit) {
      page.next_after = page.rows.back().id;
      break;
    }
    page.rows.push_back(read(st));
  }
  st.reset();
  return page;
}

RunRow read_run(Statement& st) {
  RunRow r;
  r.id = st.column_int(0);
  r.run_key = st.column_text(1);
  if (!st.column_is_null(2)) r.mission_id = st.column_int(2);
  r.status = st.column_text(3);
  r.started_utc = st.column_text(4);
  r.ended_utc = st.column_text(5);
  r.message = st.column_text(6);
  r.visits = st.column_int(7);
  return r;
}

constexpr const char* kRunColumns =
    "SELECT u.id, coalesce(u.run_key, ''), u.mission_id, u.status, u.started_utc, "
    "coalesce(u.ended_utc, ''), coalesce(u.message, ''), "
    "(SELECT count(*) FROM ring_visits c WHERE c.run_id = u.id) FROM runs u ";

FluxRow read_flux(Statement& st) {
  FluxRow r;
  r.id = st.column_int(0);
  r.visit_id = st.column_int(1);
  r.gas = st.column_text(2);
  r.model = st.column_text(3);
  r.flux = st.column_optional_double(4);
  r.units = st.column_text(5);
  r.r2 = st.column_optional_double(6);
  r.rmse = st.column_optional_double(7);
  r.p_value = st.column_optional_double(8);
  r.mdf = st.column_optional_double(9);
  r.g_factor = st.column_optional_double(10);
  r.kappa_max = st.column_optional_double(11);
  r.n = st.column_int(12);
  r.best = st.column_int(13) != 0;
  r.flags = st.column_text(14);
  r.se = st.column_optional_double(15);
  r.aicc = st.column_optional_double(16);
  r.window_start_s = st.column_optional_double(17);
  r.window_end_s = st.column_optional_double(18);
  return r;
}

constexpr const char* kFluxColumns =
    "SELECT x.id, x.visit_id, x.gas, x.model, x.flux, x.flux_units, x.r2, x.rmse, x.p_value, "
    "x.mdf, x.g_factor, x.kappa_max, coalesce(x.n_obs, 0), x.best, x.flags, x.se, x.aicc, "
    "x.window_start_s, x.window_end_s FROM fluxes x ";

}  // namespace

Page<RunRow> HistoryRepository::runs(const HistoryQuery& q) {
  check_limit(q.limit);
  auto st =
      db_.prepare(std::string(kRunColumns) +
                  "WHERE (?3 IS NULL OR u.id = ?3) "
                  "AND ((?1 IS NULL AND ?2 IS NULL) OR EXISTS (SELECT 1 FROM ring_visits v "
                  "JOIN rings r ON v.ring_id = r.id JOIN sites s ON r.site_id = s.id "
                  "WHERE v.run_id = u.id AND (?1 IS NULL OR s.name = ?1) "
                  "AND (?2 IS NULL OR r.name = ?2))) " +
                  time_window("u.started_utc", true) + "AND u.id > ?6 ORDER BY u.id LIMIT ?7");
  bind_query(st, q, true);
  return collect<RunRow>(st, q.limit, true, read_run);
}

std::optional<RunRow> HistoryRepository::run(std::int64_t id) {
  auto st = db_.prepare(std::string(kRunColumns) + "WHERE u.id = ?1");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  return read_run(st);
}

Page<VisitRow> HistoryRepository::visit_page(const HistoryQuery& q, bool paged) {
  if (paged) check_limit(q.limit);
  auto st = db_.prepare(
      std::string("SELECT v.id, coalesce(v.visit_key, 'visit-' || v.id), v.run_id, r.name, s.name, "
                  "v.started_utc, coalesce(v.ended_utc, ''), v.status, coalesce(v.message, ''), "
                  "v.chamber_area_m2, v.chamber_volume_m3, v.chamber_pressure_pa, "
                  "v.chamber_temperature_k, r.lat_deg, r.lon_deg, v.tcp_error_m, "
                  "(SELECT min(f.window_start_s) FROM fluxes f WHERE f.visit_id = v.id), "
                  "(SELECT max(f.window_end_s) FROM fluxes f WHERE f.visit_id = v.id), "
                  "v.attempt, coalesce(v.targeting, ''), v.staging_time_s, v.sealed "
                  "FROM ring_visits v JOIN rings r ON v.ring_id = r.id "
                  "JOIN sites s ON r.site_id = s.id WHERE ") +
      kWhereVisit + time_window("v.started_utc", true) + "AND v.id > ?6 ORDER BY v.id LIMIT ?7");
  bind_query(st, q, paged);
  return collect<VisitRow>(st, q.limit, paged, [](Statement& s) {
    VisitRow v;
    v.id = s.column_int(0);
    v.key = s.column_text(1);
    v.run_id = s.column_int(2);
    v.ring = s.column_text(3);
    v.site = s.column_text(4);
    v.started_utc = s.column_text(5);
    v.ended_utc = s.column_text(6);
    v.status = s.column_text(7);
    v.message = s.column_text(8);
    v.area_m2 = s.column_optional_double(9);
    v.volume_m3 = s.column_optional_double(10);
    v.pressure_pa = s.column_optional_double(11);
    v.temperature_k = s.column_optional_double(12);
    v.lat_deg = s.column_optional_double(13);
    v.lon_deg = s.column_optional_double(14);
    v.tcp_error_m = s.column_optional_double(15);
    v.window_start_s = s.column_optional_double(16);
    v.window_end_s = s.column_optional_double(17);
    if (!s.column_is_null(18)) v.attempt = s.column_int(18);
    v.targeting = s.column_text(19);
    v.staging_time_s = s.column_optional_double(20);
    if (!s.column_is_null(21)) v.sealed = s.column_int(21) != 0;
    return v;
  });
}

Page<VisitRow> HistoryRepository::visits(const HistoryQuery& q) { return visit_page(q, true); }

std::vector<VisitRow> HistoryRepository::all_visits(const HistoryQuery& q) {
  return visit_page(q, false).rows;
}

std::vector<FluxRow> HistoryRepository::fluxes_of(std::int64_t visit_id) {
  auto st =
      db_.prepare(std::string(kFluxColumns) + "WHERE x.visit_id = ?1 ORDER BY x.gas, x.model");
  st.bind(1, visit_id);
  return collect<FluxRow>(st, 0, false, read_flux).rows;
}

Page<FluxRow> HistoryRepository::fluxes(const HistoryQuery& q) {
  check_limit(q.limit);
  auto st =
      db_.prepare(std::string(kFluxColumns) + kJoinVisit + "WHERE " + kWhereVisit +
                  time_window("v.started_utc", true) + "AND x.id > ?6 ORDER BY x.id LIMIT ?7");
  bind_query(st, q, true);
  return collect<FluxRow>(st, q.limit, true, read_flux);
}

Page<GasSampleRow> HistoryRepository::gas_samples(const HistoryQuery& q) {
  check_limit(q.limit);
  auto st = db_.prepare(
      std::string("SELECT x.id, x.visit_id, x.analyzer, x.t_s, x.wall_utc_s, x.co2_ppm, "
                  "x.ch4_ppb, x.n2o_ppb, x.h2o_ppm, x.cell_pressure_pa, x.cell_temperature_k, "
                  "coalesce(x.diag, 0) FROM gas_samples x ") +
      kJoinVisit + "WHERE " + kWhereVisit + time_window("x.wall_utc_s", false) +
      "AND x.id > ?6 ORDER BY x.id LIMIT ?7");
  bind_query(st, q, true);
  return collect<GasSampleRow>(st, q.limit, true, [](Statement& s) {
    GasSampleRow g;
    g.id = s.column_int(0);
    g.visit_id = s.column_int(1);
    g.analyzer = s.column_text(2);
    g.t_s = s.column_double(3);
    g.wall_utc_s = s.column_double(4);
    g.co2_ppm = s.column_optional_double(5);
    g.ch4_ppb = s.column_optional_double(6);
    g.n2o_ppb = s.column_optional_double(7);
    g.h2o_ppm = s.column_optional_double(8);
    g.cell_pressure_pa = s.column_optional_double(9);
    g.cell_temperature_k = s.column_optional_double(10);
    g.diag = s.column_int(11);
    return g;
  });
}

Page<PoseRow> HistoryRepository::poses(const HistoryQuery& q) {
  check_limit(q.limit);
  auto st = db_.prepare(
      "SELECT id, t_s, wall_utc_s, x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad, vx_mps, wz_rps, "
      "source FROM poses WHERE (?1 IS NULL OR wall_utc_s >= ?1) AND (?2 IS NULL OR wall_utc_s < "
      "?2) AND id > ?3 ORDER BY id LIMIT ?4");
  st.bind(1, q.from_unix_s).bind(2, q.to_unix_s).bind(3, q.after_id).bind(4, q.limit + 1);
  return collect<PoseRow>(st, q.limit, true, [](Statement& s) {
    PoseRow p;
    p.id = s.column_int(0);
    p.t_s = s.column_double(1);
    p.wall_utc_s = s.column_double(2);
    p.x_m = s.column_double(3);
    p.y_m = s.column_double(4);
    p.z_m = s.column_double(5);
    p.roll_rad = s.column_double(6);
    p.pitch_rad = s.column_double(7);
    p.yaw_rad = s.column_double(8);
    p.vx_mps = s.column_double(9);
    p.wz_rps = s.column_double(10);
    p.source = s.column_text(11);
    return p;
  });
}

Page<EventRow> HistoryRepository::events(std::int64_t since, int limit, const HistoryQuery& time) {
  check_limit(limit);
  auto st = db_.prepare(
      "SELECT id, t_s, wall_utc_s, level, kind, message FROM events WHERE id > ?1 "
      "AND (?2 IS NULL OR wall_utc_s >= ?2) AND (?3 IS NULL OR wall_utc_s < ?3) "
      "ORDER BY id LIMIT ?4");
  st.bind(1, since).bind(2, time.from_unix_s).bind(3, time.to_unix_s).bind(4, limit + 1);
  return collect<EventRow>(st, limit, true, [](Statement& s) {
    EventRow e;
    e.id = s.column_int(0);
    e.t_s = s.column_double(1);
    e.wall_utc_s = s.column_double(2);
    e.level = s.column_text(3);
    e.kind = s.column_text(4);
    e.message = s.column_text(5);
    return e;
  });
}

}  // namespace we::db
