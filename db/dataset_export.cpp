#include "db/dataset_export.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "db/migrations.hpp"
#include "robot/gas/flux.hpp"

namespace we::db {

namespace {

/// Rows are formatted into one buffer that goes to the stream in large
/// writes: an ostream << per field would double the export's time. Without a
/// stream it only builds a string (take()).
class Sink {
 public:
  explicit Sink(std::ostream* out = nullptr) : out_(out) {
    buf_.reserve(out ? kChunk + 4096 : 256);
  }

  Sink& raw(std::string_view s) {
    buf_.append(s);
    return *this;
  }
  Sink& ch(char c) {
    buf_.push_back(c);
    return *this;
  }
  /// Shortest round-trip form; nothing for NaN or infinity (an empty CSV field).
  Sink& num(double v) {
    if (!std::isfinite(v)) return *this;
    char tmp[32];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.append(tmp, r.ptr);
    return *this;
  }
  Sink& num(std::optional<double> v) { return v ? num(*v) : *this; }
  Sink& integer(std::int64_t v) {
    char tmp[24];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.append(tmp, r.ptr);
    return *this;
  }
  /// RFC 4180: quoted when it holds a comma, quote or line break.
  Sink& csv_text(std::string_view s) {
    if (s.find_first_of(",\"\r\n") == std::string_view::npos) return raw(s);
    ch('"');
    for (char c : s) {
      if (c == '"') ch('"');
      ch(c);
    }
    return ch('"');
  }
  Sink& json_text(std::string_view s) { return raw(nlohmann::json(std::string(s)).dump()); }
  Sink& json_num(std::optional<double> v) {
    if (!v || !std::isfinite(*v)) return raw("null");
    return num(*v);
  }
  /// Ends a row; the buffer goes out when it is large.
  void end_row() {
    ch('\n');
    if (out_ && buf_.size() >= kChunk) flush();
  }
  void flush() {
    if (!out_) return;
    out_->write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
    buf_.clear();
    if (!*out_) throw std::ios_base::failure("export: the output cannot be written");
  }
  std::string take() { return std::move(buf_); }

 private:
  static constexpr std::size_t kChunk = 1 << 16;
  std::ostream* out_;
  std::string buf_;
};

/// "2026-12-15T12:00:00.123Z" from Unix seconds.
void iso_utc(Sink& out, double unix_s) {
  const double whole = std::floor(unix_s);
  const auto t = static_cast<std::time_t>(whole);
  int ms = static_cast<int>(std::lround((unix_s - whole) * 1000.0));
  std::time_t tt = t;
  if (ms == 1000) {
    ms = 0;
    ++tt;
  }
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char tmp[40];
  const int n =
      std::snprintf(tmp, sizeof tmp, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                    tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
  out.raw(std::string_view(tmp, static_cast<std::size_t>(n)));
}

using Visit = VisitRow;

std::int64_t scalar(Database& db, const std::string& sql, const std::string& arg) {
  auto st = db.prepare(sql);
  st.bind(1, arg);
  st.step();
  return st.column_int(0);
}

/// Throws ExportError when the filter names a site, ring or run that is not there.
void check_filter(Database& db, const ExportFilter& f) {
  if (!f.site.empty() && scalar(db, "SELECT count(*) FROM sites WHERE name = ?1", f.site) == 0)
    throw ExportError("no site named '" + f.site + "' in " + db.path().string());
  if (!f.ring.empty()) {
    auto st = db.prepare(
        "SELECT s.name FROM rings r JOIN sites s ON r.site_id = s.id WHERE r.name = ?1 AND (?2 IS "
        "NULL OR s.name = ?2) ORDER BY s.name");
    st.bind(1, f.ring).bind_or_null(2, f.site);
    std::vector<std::string> sites;
    while (st.step()) sites.push_back(st.column_text(0));
    if (sites.empty())
      throw ExportError("no ring named '" + f.ring + "'" +
                        (f.site.empty() ? "" : " at site '" + f.site + "'"));
    if (sites.size() > 1) {
      std::string list;
      for (const auto& s : sites) list += (list.empty() ? "" : ", ") + s;
      throw ExportError("ring '" + f.ring + "' is at several sites (" + list +
                        "): name the site with --site");
    }
  }
  if (f.run) {
    auto st = db.prepare("SELECT count(*) FROM runs WHERE id = ?1");
    st.bind(1, *f.run);
    st.step();
    if (st.column_int(0) == 0)
      throw ExportError("no run with id " + std::to_string(*f.run) + " in " + db.path().string());
  }
}

std::optional<double> scaled(std::optional<double> v, double factor, double offset = 0.0) {
  return v ? std::optional<double>(*v * factor + offset) : std::nullopt;
}

// ---- raw concentrations ------------------------------------------------

// goFlux's names (R/goFlux.R, R/import.LI7810.R): concentrations dry, Pcham
// in kPa, Tcham in degC, Area in cm2, Vtot in L. Etime is 0 at the first
// sample inside the fitted window (goFlux stops otherwise) and flag is 1
// inside it. One UniqueID per closure and analyzer: the LI-7810 and the
// LI-7820 sample at different instants.
constexpr std::string_view kSamplesHeader =
    "UniqueID,visit,POSIX.time,time_utc,Etime,flag,closure_t_s,analyzer,CO2dry_ppm,CH4dry_ppb,"
    "N2Odry_ppb,H2O_ppm,CO2_prec,CH4_prec,N2O_prec,H2O_prec,cell_pressure_kPa,"
    "cell_temperature_C,Pcham,Tcham,Area,Vtot,run,ring,site,lat,lon\n";

// goFlux's LI-7810 and LI-7820 imports give H2O a precision of 45 ppm.
constexpr double kH2oPrecisionPpm = 45.0;

ExportSummary export_samples(Database& db, const std::vector<Visit>& visits, const ExportFilter& f,
                             Sink& out, const ExportProgress& progress) {
  out.raw(kSamplesHeader);
  std::uint64_t total = 0;
  {
    auto n = db.prepare(
        "SELECT count(*) FROM gas_samples WHERE visit_id = ?1 AND (?2 IS NULL OR wall_utc_s >= "
        "?2) AND (?3 IS NULL OR wall_utc_s < ?3)");
    for (const auto& v : visits) {
      n.bind(1, v.id).bind(2, f.from_unix_s).bind(3, f.to_unix_s);
      n.step();
      total += static_cast<std::uint64_t>(n.column_int(0));
      n.reset();
    }
  }
  auto first_in_window = db.prepare(
      "SELECT analyzer, min(t_s) FROM gas_samples WHERE visit_id = ?1 AND t_s >= ?2 AND t_s <= ?3 "
      "GROUP BY analyzer");
  auto rows = db.prepare(
      "SELECT analyzer, t_s, wall_utc_s, co2_ppm, ch4_ppb, n2o_ppb, h2o_ppm, cell_pressure_pa, "
      "cell_temperature_k FROM gas_samples WHERE visit_id = ?1 AND (?2 IS NULL OR wall_utc_s >= "
      "?2) AND (?3 IS NULL OR wall_utc_s < ?3) ORDER BY analyzer, t_s");
  const double co2_prec = gas::default_precision(gas::Gas::kCo2);
  const double ch4_prec = gas::default_precision(gas::Gas::kCh4);
  const double n2o_prec = gas::default_precision(gas::Gas::kN2o);
  std::uint64_t done = 0;
  for (const auto& v : visits) {
    std::map<std::string, double> etime0;  // per analyzer: t_s of the first sample in the window
    const bool windowed = v.window_start_s && v.window_end_s;
    if (windowed) {
      first_in_window.bind(1, v.id).bind(2, *v.window_start_s).bind(3, *v.window_end_s);
      while (first_in_window.step())
        etime0[first_in_window.column_text(0)] = first_in_window.column_double(1);
      first_in_window.reset();
    }
    // What repeats on each of the visit's rows, formatted once.
    Sink t;
    t.ch(',').num(scaled(v.pressure_pa, 1e-3)).ch(',').num(scaled(v.temperature_k, 1.0, -273.15));
    t.ch(',').num(scaled(v.area_m2, 1e4)).ch(',').num(scaled(v.volume_m3, 1e3));
    t.ch(',').integer(v.run_id).ch(',').csv_text(v.ring).ch(',').csv_text(v.site);
    t.ch(',').num(v.lat_deg).ch(',').num(v.lon_deg);
    const std::string tail = t.take();
    rows.bind(1, v.id).bind(2, f.from_unix_s).bind(3, f.to_unix_s);
    while (rows.step()) {
      const std::string analyzer = rows.column_text(0);
      const double t_s = rows.column_double(1);
      const auto zero = etime0.find(analyzer);
      const bool flag =
          windowed && zero != etime0.end() && t_s >= *v.window_start_s && t_s <= *v.window_end_s;
      out.csv_text(v.key).ch('_').csv_text(analyzer).ch(',').csv_text(v.key).ch(',');
      out.num(rows.column_double(2)).ch(',');
      iso_utc(out, rows.column_double(2));
      out.ch(',');
      if (zero != etime0.end()) out.num(t_s - zero->second);
      out.ch(',').ch(flag ? '1' : '0').ch(',').num(t_s).ch(',').csv_text(analyzer).ch(',');
      for (int c = 3; c <= 6; ++c) out.num(rows.column_optional_double(c)).ch(',');
      out.num(co2_prec).ch(',').num(ch4_prec).ch(',').num(n2o_prec).ch(',');
      out.num(kH2oPrecisionPpm).ch(',').num(scaled(rows.column_optional_double(7), 1e-3)).ch(',');
      out.num(scaled(rows.column_optional_double(8), 1.0, -273.15)).raw(tail);
      out.end_row();
      if (++done % 20000 == 0 && progress) progress(done, total);
    }
    rows.reset();
  }
  return {done, visits.size()};
}

// ---- fluxes ------------------------------------------------------------

// One row per closure and gas. Flux, SE, RMSE and MDF are in flux_units
// (umol m-2 s-1 for CO2, nmol m-2 s-1 for CH4 and N2O); the other units are
// in the column names.
constexpr std::string_view kFluxesHeader =
    "visit,run,site,ring,started_utc,ended_utc,status,gas,flux_units,best.model,best.flux,"
    "LM.flux,LM.SE,LM.r2,LM.RMSE,LM.p.val,LM.AICc,HM.flux,HM.SE,HM.r2,HM.RMSE,HM.AICc,MDF,g.fact,"
    "k.max_per_s,nb.obs,window_start_s,window_end_s,flags,lat,lon,Area_cm2,Vtot_L,Pcham_kPa,"
    "Tcham_C,tcp_error_m\n";

ExportSummary export_fluxes(HistoryRepository& history, const std::vector<Visit>& visits, Sink& out,
                            const ExportProgress& progress) {
  out.raw(kFluxesHeader);
  std::uint64_t rows = 0;
  std::uint64_t done_visits = 0;
  for (const auto& v : visits) {
    const auto fluxes = history.fluxes_of(v.id);
    // Rows come ordered by gas, then model (hm before lm).
    for (std::size_t i = 0; i < fluxes.size();) {
      const FluxRow* lm = nullptr;
      const FluxRow* hm = nullptr;
      const std::string gas = fluxes[i].gas;
      for (; i < fluxes.size() && fluxes[i].gas == gas; ++i)
        (fluxes[i].model == "lm" ? lm : hm) = &fluxes[i];
      const FluxRow& any = lm ? *lm : *hm;
      const FluxRow* best = lm && lm->best ? lm : hm && hm->best ? hm : nullptr;
      out.csv_text(v.key).ch(',').integer(v.run_id).ch(',').csv_text(v.site).ch(',');
      out.csv_text(v.ring).ch(',').csv_text(v.started_utc).ch(',').csv_text(v.ended_utc).ch(',');
      out.csv_text(v.status).ch(',').csv_text(gas).ch(',').csv_text(any.units).ch(',');
      out.raw(best ? (best == lm ? "LM" : "HM") : "").ch(',').num(best ? best->flux : std::nullopt);
      auto model = [&](const FluxRow* m, bool with_p) {
        out.ch(',').num(m ? m->flux : std::nullopt).ch(',').num(m ? m->se : std::nullopt);
        out.ch(',').num(m ? m->r2 : std::nullopt).ch(',').num(m ? m->rmse : std::nullopt);
        if (with_p) out.ch(',').num(m ? m->p_value : std::nullopt);
        out.ch(',').num(m ? m->aicc : std::nullopt);
      };
      model(lm, true);
      model(hm, false);
      out.ch(',').num(any.mdf).ch(',').num(any.g_factor).ch(',').num(any.kappa_max);
      out.ch(',').integer(any.n).ch(',').num(any.window_start_s).ch(',').num(any.window_end_s);
      out.ch(',');
      out.csv_text(any.flags).ch(',').num(v.lat_deg).ch(',').num(v.lon_deg).ch(',');
      out.num(scaled(v.area_m2, 1e4)).ch(',').num(scaled(v.volume_m3, 1e3)).ch(',');
      out.num(scaled(v.pressure_pa, 1e-3)).ch(',').num(scaled(v.temperature_k, 1.0, -273.15));
      out.ch(',').num(v.tcp_error_m);
      out.end_row();
      ++rows;
    }
    if (progress && ++done_visits % 100 == 0) progress(done_visits, visits.size());
  }
  return {rows, visits.size()};
}

// ---- GeoJSON -----------------------------------------------------------

void json_best_fluxes(Sink& out, const std::vector<FluxRow>& fluxes) {
  out.ch('{');
  bool first = true;
  for (const auto& f : fluxes) {
    if (!f.best) continue;
    if (!first) out.ch(',');
    first = false;
    out.json_text(f.gas).raw(":{\"flux\":").json_num(f.flux).raw(",\"units\":");
    out.json_text(f.units).raw(",\"model\":").json_text(f.model).raw(",\"mdf\":");
    out.json_num(f.mdf).raw(",\"flags\":").json_text(f.flags).ch('}');
  }
  out.ch('}');
}

ExportSummary export_geojson(Database& db, HistoryRepository& history,
                             const std::vector<Visit>& visits, const ExportFilter& f, Sink& out) {
  // RFC 7946: WGS 84 longitude, latitude; no "crs" member.
  out.raw("{\"type\":\"FeatureCollection\",\"features\":[");
  auto rings = db.prepare(
      "SELECT r.name, s.name, r.lat_deg, r.lon_deg, r.x_m, r.y_m, r.collar_height_m, "
      "r.inner_diameter_m, r.retired FROM rings r JOIN sites s ON r.site_id = s.id "
      "WHERE (?1 IS NULL OR s.name = ?1) AND (?2 IS NULL OR r.name = ?2) "
      "AND r.lat_deg IS NOT NULL AND r.lon_deg IS NOT NULL ORDER BY s.name, r.name");
  rings.bind_or_null(1, f.site).bind_or_null(2, f.ring);
  std::uint64_t n = 0;
  while (rings.step()) {
    const std::string ring = rings.column_text(0);
    const std::string site = rings.column_text(1);
    std::int64_t count = 0;
    const Visit* latest = nullptr;  // the latest selected visit with fluxes
    std::vector<FluxRow> latest_fluxes;
    for (auto it = visits.rbegin(); it != visits.rend(); ++it) {
      if (it->ring != ring || it->site != site) continue;
      ++count;
      if (latest) continue;
      auto rows = history.fluxes_of(it->id);
      if (!rows.empty()) {
        latest = &*it;
        latest_fluxes = std::move(rows);
      }
    }
    if (n++ > 0) out.ch(',');
    out.raw("{\"type\":\"Feature\",\"geometry\":{\"type\":\"Point\",\"coordinates\":[");
    out.num(rings.column_double(3)).ch(',').num(rings.column_double(2)).raw("]},");
    out.raw("\"properties\":{\"site\":").json_text(site).raw(",\"ring\":").json_text(ring);
    out.raw(",\"x_m\":").num(rings.column_double(4)).raw(",\"y_m\":").num(rings.column_double(5));
    out.raw(",\"collar_height_m\":").num(rings.column_double(6));
    out.raw(",\"inner_diameter_m\":").num(rings.column_double(7));
    out.raw(",\"retired\":").raw(rings.column_int(8) ? "true" : "false");
    out.raw(",\"visits\":").integer(count).raw(",\"latest_visit\":");
    if (latest)
      out.json_text(latest->key);
    else
      out.raw("null");
    out.raw(",\"latest_visit_utc\":");
    if (latest)
      out.json_text(latest->started_utc);
    else
      out.raw("null");
    out.raw(",\"fluxes\":");
    json_best_fluxes(out, latest_fluxes);
    out.raw("}}");
    out.end_row();
  }
  out.raw("]}\n");
  return {n, visits.size()};
}

// ---- whole runs as JSON ------------------------------------------------

ExportSummary export_runs(Database& db, HistoryRepository& history,
                          const std::vector<Visit>& visits, const ExportFilter& f, Sink& out,
                          const ExportProgress& progress) {
  std::vector<std::int64_t> run_ids;
  if (f.run) run_ids.push_back(*f.run);
  for (const auto& v : visits)
    if (std::find(run_ids.begin(), run_ids.end(), v.run_id) == run_ids.end())
      run_ids.push_back(v.run_id);
  auto run = db.prepare(
      "SELECT id, coalesce(run_key, ''), status, started_utc, ended_utc, message, mission_id, "
      "(julianday(started_utc) - 2440587.5) * 86400.0, "
      "(julianday(ended_utc) - 2440587.5) * 86400.0 FROM runs WHERE id = ?1");
  // Run times are stored rounded to the millisecond: the window is 1 ms wider
  // at each end so that the events of its first and last millisecond are in.
  auto events = db.prepare(
      "SELECT id, t_s, wall_utc_s, level, kind, message FROM events WHERE wall_utc_s > ?1 - 0.001 "
      "AND "
      "(?2 IS NULL OR wall_utc_s < ?2 + 0.001) ORDER BY id");
  auto samples = db.prepare(
      "SELECT analyzer, t_s, wall_utc_s, co2_ppm, ch4_ppb, n2o_ppb, h2o_ppm, cell_pressure_pa, "
      "cell_temperature_k, diag FROM gas_samples WHERE visit_id = ?1 AND (?2 IS NULL OR "
      "wall_utc_s >= ?2) AND (?3 IS NULL OR wall_utc_s < ?3) ORDER BY analyzer, t_s");
  out.raw("{\"format\":\"wetexplorer-runs\",\"schema_version\":");
  out.integer(latest_schema_version()).raw(",\"runs\":[");
  std::uint64_t n = 0;
  for (const auto id : run_ids) {
    run.bind(1, id);
    if (!run.step()) {
      run.reset();
      continue;
    }
    if (n++ > 0) out.ch(',');
    out.raw("\n{\"id\":").integer(id).raw(",\"run_key\":").json_text(run.column_text(1));
    out.raw(",\"status\":").json_text(run.column_text(2));
    out.raw(",\"started_utc\":").json_text(run.column_text(3)).raw(",\"ended_utc\":");
    if (run.column_is_null(4))
      out.raw("null");
    else
      out.json_text(run.column_text(4));
    out.raw(",\"message\":");
    if (run.column_is_null(5))
      out.raw("null");
    else
      out.json_text(run.column_text(5));
    out.raw(",\"mission_id\":");
    if (run.column_is_null(6))
      out.raw("null");
    else
      out.integer(run.column_int(6));
    const double started = run.column_double(7);
    const std::optional<double> ended = run.column_optional_double(8);
    run.reset();
    out.raw(",\"visits\":[");
    bool first_visit = true;
    for (const auto& v : visits) {
      if (v.run_id != id) continue;
      if (!first_visit) out.ch(',');
      first_visit = false;
      out.raw("\n{\"visit\":").json_text(v.key).raw(",\"site\":").json_text(v.site);
      out.raw(",\"ring\":").json_text(v.ring).raw(",\"status\":").json_text(v.status);
      out.raw(",\"started_utc\":").json_text(v.started_utc);
      out.raw(",\"ended_utc\":").json_text(v.ended_utc).raw(",\"message\":").json_text(v.message);
      out.raw(",\"tcp_error_m\":").json_num(v.tcp_error_m);
      out.raw(",\"attempt\":");
      if (v.attempt)
        out.integer(*v.attempt);
      else
        out.raw("null");
      out.raw(",\"targeting\":");
      if (v.targeting.empty())
        out.raw("null");
      else
        out.json_text(v.targeting);
      out.raw(",\"staging_time_s\":").json_num(v.staging_time_s);
      out.raw(",\"sealed\":").raw(v.sealed ? (*v.sealed ? "true" : "false") : "null");
      out.raw(",\"chamber\":{\"area_m2\":").json_num(v.area_m2);
      out.raw(",\"volume_m3\":").json_num(v.volume_m3);
      out.raw(",\"pressure_pa\":").json_num(v.pressure_pa);
      out.raw(",\"temperature_k\":").json_num(v.temperature_k).raw("},\"fluxes\":[");
      const auto rows = history.fluxes_of(v.id);
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto& r = rows[i];
        if (i > 0) out.ch(',');
        out.raw("{\"gas\":").json_text(r.gas).raw(",\"model\":").json_text(r.model);
        out.raw(",\"flux\":").json_num(r.flux).raw(",\"units\":").json_text(r.units);
        out.raw(",\"se\":").json_num(r.se).raw(",\"r2\":").json_num(r.r2);
        out.raw(",\"rmse\":").json_num(r.rmse).raw(",\"p_value\":").json_num(r.p_value);
        out.raw(",\"aicc\":").json_num(r.aicc).raw(",\"mdf\":").json_num(r.mdf);
        out.raw(",\"g_factor\":").json_num(r.g_factor).raw(",\"kappa_max\":");
        out.json_num(r.kappa_max).raw(",\"n\":").integer(r.n);
        out.raw(",\"best\":").raw(r.best ? "true" : "false").raw(",\"flags\":").json_text(r.flags);
        out.raw(",\"window_start_s\":").json_num(r.window_start_s);
        out.raw(",\"window_end_s\":").json_num(r.window_end_s);
        out.ch('}');
      }
      out.raw("],\"samples\":[");
      samples.bind(1, v.id).bind(2, f.from_unix_s).bind(3, f.to_unix_s);
      bool first_sample = true;
      while (samples.step()) {
        if (!first_sample) out.ch(',');
        first_sample = false;
        out.raw("{\"analyzer\":").json_text(samples.column_text(0));
        out.raw(",\"t_s\":").num(samples.column_double(1));
        out.raw(",\"wall_utc_s\":").num(samples.column_double(2));
        out.raw(",\"co2_ppm\":").json_num(samples.column_optional_double(3));
        out.raw(",\"ch4_ppb\":").json_num(samples.column_optional_double(4));
        out.raw(",\"n2o_ppb\":").json_num(samples.column_optional_double(5));
        out.raw(",\"h2o_ppm\":").json_num(samples.column_optional_double(6));
        out.raw(",\"cell_pressure_pa\":").json_num(samples.column_optional_double(7));
        out.raw(",\"cell_temperature_k\":").json_num(samples.column_optional_double(8));
        out.raw(",\"diag\":").integer(samples.column_int(9)).ch('}');
        out.end_row();
      }
      samples.reset();
      out.raw("]}");
    }
    out.raw("],\"events\":[");
    events.bind(1, started).bind(2, ended);
    bool first_event = true;
    while (events.step()) {
      if (!first_event) out.ch(',');
      first_event = false;
      out.raw("{\"seq\":").integer(events.column_int(0)).raw(",\"t_s\":");
      out.num(events.column_double(1)).raw(",\"wall_utc_s\":").num(events.column_double(2));
      out.raw(",\"level\":").json_text(events.column_text(3));
      out.raw(",\"kind\":").json_text(events.column_text(4));
      out.raw(",\"message\":").json_text(events.column_text(5)).ch('}');
      out.end_row();
    }
    events.reset();
    out.raw("]}");
    if (progress) progress(n, run_ids.size());
  }
  out.raw("]}\n");
  return {n, visits.size()};
}

}  // namespace

std::optional<ExportFormat> parse_export_format(std::string_view name) {
  if (name == "csv") return ExportFormat::kSamplesCsv;
  if (name == "fluxes-csv") return ExportFormat::kFluxesCsv;
  if (name == "geojson") return ExportFormat::kGeoJson;
  if (name == "json") return ExportFormat::kRunJson;
  return std::nullopt;
}

std::optional<double> parse_iso_utc(Database& db, const std::string& iso) {
  // julianday() would also read a bare number as a Julian day: require a date.
  if (iso.size() < 10 || iso[4] != '-' || iso[7] != '-') return std::nullopt;
  auto st = db.prepare("SELECT (julianday(?1) - 2440587.5) * 86400.0");
  st.bind(1, iso);
  st.step();
  if (st.column_is_null(0)) return std::nullopt;
  return st.column_double(0);
}

ExportSummary export_dataset(Database& db, ExportFormat format, const ExportFilter& filter,
                             std::ostream& out, const ExportProgress& progress) {
  require_current_schema(db);
  check_filter(db, filter);
  HistoryRepository history(db);
  const auto visits = history.all_visits(filter);
  Sink sink(&out);
  ExportSummary summary;
  switch (format) {
    case ExportFormat::kSamplesCsv:
      summary = export_samples(db, visits, filter, sink, progress);
      break;
    case ExportFormat::kFluxesCsv:
      summary = export_fluxes(history, visits, sink, progress);
      break;
    case ExportFormat::kGeoJson:
      summary = export_geojson(db, history, visits, filter, sink);
      break;
    case ExportFormat::kRunJson:
      summary = export_runs(db, history, visits, filter, sink, progress);
      break;
  }
  sink.flush();
  out.flush();
  return summary;
}

}  // namespace we::db
