#include "db/record_writer.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "db/database.hpp"
#include "db/site_repository.hpp"

namespace we::db {

namespace {

using SteadyClock = std::chrono::steady_clock;

std::size_t kind_index(const runtime::Record& record) { return record.index(); }

std::optional<double> finite_or_null(double v) {
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

}  // namespace

const char* to_string(RecordKind kind) {
  switch (kind) {
    case RecordKind::kPose:
      return "pose";
    case RecordKind::kEvent:
      return "event";
    case RecordKind::kVisit:
      return "visit";
    case RecordKind::kGasSample:
      return "gas_sample";
    case RecordKind::kFlux:
      return "flux";
    case RecordKind::kRun:
      return "run";
    case RecordKind::kRing:
      return "ring";
    case RecordKind::kSiteEdit:
      return "site_edit";
  }
  return "?";
}

std::uint64_t WriterStats::written() const {
  std::uint64_t n = 0;
  for (const auto& k : kinds) n += k.written;
  return n;
}

std::uint64_t WriterStats::dropped() const {
  std::uint64_t n = 0;
  for (const auto& k : kinds) n += k.dropped + k.rejected + k.lost;
  return n;
}

std::vector<std::string> WriterParams::validate() const {
  std::vector<std::string> errors;
  auto at_least_one = [&](const char* key, std::size_t v) {
    if (v < 1) errors.push_back(std::string(key) + ": must be at least 1 (got 0)");
  };
  at_least_one("pose_capacity", pose_capacity);
  at_least_one("science_capacity", science_capacity);
  at_least_one("batch_max", batch_max);
  auto within = [&](const char* key, double v, double lo, double hi, const char* unit) {
    if (!(v > lo && v <= hi)) {
      std::ostringstream m;
      m << key << ": must be within (" << lo << ", " << hi << "] " << unit << " (got " << v << ")";
      errors.push_back(m.str());
    }
  };
  within("flush_interval_s", flush_interval_s, 0.0, 10.0, "s");
  within("retry_initial_s", retry_initial_s, 0.0, 60.0, "s");
  within("retry_max_s", retry_max_s, 0.0, 600.0, "s");
  if (retry_max_s < retry_initial_s) {
    std::ostringstream m;
    m << "retry_max_s: must not be below retry_initial_s (" << retry_initial_s << " s; got "
      << retry_max_s << ")";
    errors.push_back(m.str());
  }
  if (!(max_size_mb >= 0.0))
    errors.push_back("max_size_mb: must be 0 (no cap) or positive (got " +
                     std::to_string(max_size_mb) + ")");
  if (!(pose_full_rate_s >= 0.0))
    errors.push_back("pose_full_rate_s: must be 0 (keep all) or positive (got " +
                     std::to_string(pose_full_rate_s) + ")");
  if (pose_keep_every < 1)
    errors.push_back("pose_keep_every: must be at least 1 (got " + std::to_string(pose_keep_every) +
                     ")");
  within("maintenance_interval_s", maintenance_interval_s, 0.0, 86400.0 * 7, "s");
  if (busy_timeout_ms < 0 || busy_timeout_ms > 60000)
    errors.push_back("busy_timeout_ms: must be within [0, 60000] ms (got " +
                     std::to_string(busy_timeout_ms) + ")");
  return errors;
}

/// The writer's connection and its prepared statements: made on the writer
/// thread, remade after a failure (the file may have been replaced).
class RecordWriter::Statements {
 public:
  Statements(const std::filesystem::path& path, const WriterParams& params)
      : db(open(path, params)),
        pose(db.prepare("INSERT INTO poses (t_s, wall_utc_s, x_m, y_m, z_m, roll_rad, pitch_rad, "
                        "yaw_rad, vx_mps, wz_rps, source) "
                        "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)")),
        // Under the number the loop gave it (live WebSocket events carry
        // it), unless another writer took that number: then the next free.
        event(db.prepare("INSERT INTO events (id, t_s, wall_utc_s, level, kind, message) "
                         "VALUES (CASE WHEN ?6 > 0 AND NOT EXISTS (SELECT 1 FROM events "
                         "WHERE id = ?6) THEN ?6 END, ?1, ?2, ?3, ?4, ?5)")),
        // Times are the records' own (when the loop offered them), not the
        // commit's, which can be hours later after a storage fault.
        run(db.prepare("INSERT INTO runs (run_key, status, started_utc) VALUES (?1, 'running', "
                       "strftime('%Y-%m-%dT%H:%M:%fZ', ?2, 'unixepoch')) "
                       "ON CONFLICT (run_key) DO NOTHING")),
        run_state(db.prepare(
            "INSERT INTO runs (run_key, status, started_utc, message, site, mission_name, "
            "mission_id, schedule_id) VALUES (?1, ?2, strftime('%Y-%m-%dT%H:%M:%fZ', ?3, "
            "'unixepoch'), ?4, ?5, nullif(?6, ''), (SELECT m.id FROM missions m JOIN sites s ON "
            "m.site_id = s.id WHERE s.name = ?5 AND m.name = ?6), "
            "(SELECT id FROM schedules WHERE id = ?8)) "
            "ON CONFLICT (run_key) DO UPDATE SET status = excluded.status, "
            "message = excluded.message, "
            "ended_utc = CASE WHEN ?7 THEN strftime('%Y-%m-%dT%H:%M:%fZ', ?3, 'unixepoch') ELSE "
            "ended_utc END")),
        // Unknown fields come as NULL and keep what an earlier record of the
        // visit stored (the mission writes the navigation, the sampling
        // cycle the chamber).
        visit(db.prepare(
            "INSERT INTO ring_visits (run_id, ring_id, started_utc, status, tcp_error_m, message, "
            "visit_key, chamber_area_m2, chamber_volume_m3, chamber_pressure_pa, "
            "chamber_temperature_k, attempt, targeting, staging_time_s, sealed, ended_utc) "
            "VALUES ("
            "(SELECT id FROM runs WHERE run_key = ?1), "
            "(SELECT r.id FROM rings r JOIN sites s ON r.site_id = s.id "
            " WHERE s.name = ?2 AND r.name = ?3), "
            "strftime('%Y-%m-%dT%H:%M:%fZ', ?13, 'unixepoch'), ?4, ?5, ?6, ?7, ?9, ?10, ?11, ?12, "
            "?14, ?15, ?16, ?17, "
            "CASE WHEN ?8 THEN strftime('%Y-%m-%dT%H:%M:%fZ', ?13, 'unixepoch') END) "
            "ON CONFLICT (visit_key) DO UPDATE SET status = excluded.status, "
            "message = excluded.message, "
            "ended_utc = CASE WHEN ?8 THEN strftime('%Y-%m-%dT%H:%M:%fZ', ?13, 'unixepoch') ELSE "
            "ended_utc END, "
            "tcp_error_m = coalesce(excluded.tcp_error_m, tcp_error_m), "
            "chamber_area_m2 = coalesce(excluded.chamber_area_m2, chamber_area_m2), "
            "chamber_volume_m3 = coalesce(excluded.chamber_volume_m3, chamber_volume_m3), "
            "chamber_pressure_pa = coalesce(excluded.chamber_pressure_pa, chamber_pressure_pa), "
            "chamber_temperature_k = coalesce(excluded.chamber_temperature_k, "
            "chamber_temperature_k), "
            "attempt = coalesce(excluded.attempt, attempt), "
            "targeting = coalesce(excluded.targeting, targeting), "
            "staging_time_s = coalesce(excluded.staging_time_s, staging_time_s), "
            "sealed = coalesce(excluded.sealed, sealed)")),
        ring(db.prepare(
            "INSERT INTO rings (site_id, name, x_m, y_m, lat_deg, lon_deg, collar_height_m, "
            "inner_diameter_m, taught_utc, taught_carr_soln, taught_sigma_m) VALUES ("
            "(SELECT id FROM sites WHERE name = ?1), ?2, ?3, ?4, ?5, ?6, ?7, ?8, "
            "strftime('%Y-%m-%dT%H:%M:%fZ', ?9, 'unixepoch'), ?10, ?11) "
            "ON CONFLICT (site_id, name) DO UPDATE SET x_m = excluded.x_m, y_m = excluded.y_m, "
            "lat_deg = excluded.lat_deg, lon_deg = excluded.lon_deg, "
            "collar_height_m = excluded.collar_height_m, "
            "inner_diameter_m = excluded.inner_diameter_m, taught_utc = excluded.taught_utc, "
            "taught_carr_soln = excluded.taught_carr_soln, "
            "taught_sigma_m = excluded.taught_sigma_m, retired = 0")),
        sample(db.prepare(
            "INSERT INTO gas_samples (visit_id, analyzer, t_s, wall_utc_s, co2_ppm, ch4_ppb, "
            "n2o_ppb, h2o_ppm, cell_temperature_k, cell_pressure_pa, diag) VALUES ("
            "(SELECT id FROM ring_visits WHERE visit_key = ?1), "
            "?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)")),
        flux(db.prepare(
            "INSERT INTO fluxes (visit_id, gas, model, flux, flux_units, r2, rmse, p_value, mdf, "
            "g_factor, kappa_max, n_obs, best, flags, se, aicc, window_start_s, window_end_s) "
            "VALUES ((SELECT id FROM ring_visits WHERE visit_key = ?1), ?2, ?3, ?4, ?5, ?6, ?7, "
            "?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18)")) {}

  static Database open(const std::filesystem::path& path, const WriterParams& params) {
    Database db(path, params.busy_timeout_ms);
    if (params.max_size_mb > 0.0) {
      auto page = db.prepare("PRAGMA page_size");
      page.step();
      const auto pages = static_cast<std::int64_t>(params.max_size_mb * 1e6 /
                                                   static_cast<double>(page.column_int(0)));
      db.exec("PRAGMA max_page_count = " + std::to_string(std::max<std::int64_t>(pages, 1)));
    }
    return db;
  }

  void reset_all() {
    for (auto* s : {&pose, &event, &run, &run_state, &visit, &ring, &sample, &flux}) s->reset();
  }

  /// Binds and runs one record's statements.
  void write(const Item& item);
  /// Site edits are rare: the repository's own statements write them.
  void write_site_edit(const runtime::SiteEditRecord& e) {
    SiteRepository sites(db);
    bool known = false;
    switch (e.edit.action) {
      case runtime::EditSite::Action::kPutRing:
        known = sites.put_ring(e.site, e.edit.ring);
        break;
      case runtime::EditSite::Action::kRetireRing:
        // Already retired is what the edit asked for.
        known = sites.retire_ring(e.site, e.edit.ring.name) || sites.id_of(e.site).has_value();
        break;
      case runtime::EditSite::Action::kReplaceZones:
        known = sites.replace_zones(e.site, e.edit.zones);
        break;
    }
    if (!known) throw DbError("site edit: no site named '" + e.site + "' in the database");
  }

  Database db;
  Statement pose, event, run, run_state, visit, ring, sample, flux;
  bool sync_full = false;
};

void RecordWriter::Statements::write(const Item& item) {
  const double wall = item.wall_utc_s;
  if (const auto* p = std::get_if<runtime::PoseRecord>(&item.record)) {
    pose.bind(1, p->t_s).bind(2, wall).bind(3, p->x).bind(4, p->y).bind(5, p->z);
    pose.bind(6, p->roll).bind(7, p->pitch).bind(8, p->yaw).bind(9, p->vx).bind(10, p->wz);
    pose.bind(11, p->source).run();
  } else if (const auto* e = std::get_if<runtime::EventRecord>(&item.record)) {
    event.bind(1, e->event.sim_time_s).bind(2, wall).bind(3, runtime::to_string(e->event.level));
    event.bind(4, e->event.kind).bind(5, e->event.message);
    event.bind(6, static_cast<std::int64_t>(e->event.seq)).run();
  } else if (const auto* v = std::get_if<runtime::VisitRecord>(&item.record)) {
    run.bind(1, v->run_key).bind(2, wall).run();
    visit.bind(13, wall).bind(1, v->run_key).bind(2, v->site).bind(3, v->ring).bind(4, v->status);
    // Unknown (0 or negative) is stored as NULL.
    auto known = [](double x) { return x > 0.0 ? std::optional<double>(x) : std::nullopt; };
    visit.bind(5, v->tcp_error_m >= 0.0 ? std::optional<double>(v->tcp_error_m) : std::nullopt);
    visit.bind(6, v->message).bind(7, v->visit_key).bind(8, v->final ? 1 : 0);
    visit.bind(9, known(v->chamber_area_m2)).bind(10, known(v->chamber_volume_m3));
    visit.bind(11, known(v->chamber_pressure_pa)).bind(12, known(v->chamber_temperature_k));
    visit.bind(14, v->attempt > 0 ? std::optional<std::int64_t>(v->attempt) : std::nullopt);
    visit.bind_or_null(15, v->targeting);
    visit.bind(16,
               v->staging_time_s >= 0.0 ? std::optional<double>(v->staging_time_s) : std::nullopt);
    visit.bind(17, v->sealed ? std::optional<std::int64_t>(*v->sealed ? 1 : 0) : std::nullopt);
    visit.run();
  } else if (const auto* u = std::get_if<runtime::RunRecord>(&item.record)) {
    run_state.bind(1, u->run_key).bind(2, u->status).bind(3, wall).bind(4, u->message);
    run_state.bind(5, u->site).bind(6, u->mission).bind(7, u->final ? 1 : 0);
    run_state.bind(8, u->schedule_id).run();
  } else if (const auto* t = std::get_if<runtime::RingRecord>(&item.record)) {
    ring.bind(1, t->site).bind(2, t->name).bind(3, t->x_m).bind(4, t->y_m).bind(5, t->lat_deg);
    ring.bind(6, t->lon_deg).bind(7, t->collar_height_m).bind(8, t->inner_diameter_m);
    ring.bind(9, wall).bind(10, t->carr_soln).bind(11, t->position_sigma_m).run();
  } else if (const auto* e = std::get_if<runtime::SiteEditRecord>(&item.record)) {
    write_site_edit(*e);
  } else if (const auto* g = std::get_if<runtime::GasSampleRecord>(&item.record)) {
    sample.bind(1, g->visit_key).bind(2, g->analyzer).bind(3, g->t_s).bind(4, wall);
    sample.bind(5, finite_or_null(g->co2_ppm)).bind(6, finite_or_null(g->ch4_ppb));
    sample.bind(7, finite_or_null(g->n2o_ppb)).bind(8, finite_or_null(g->h2o_ppm));
    sample.bind(9, g->cell_temperature_k).bind(10, g->cell_pressure_pa).bind(11, g->diag).run();
  } else if (const auto* f = std::get_if<runtime::FluxRecord>(&item.record)) {
    flux.bind(1, f->visit_key).bind(2, f->gas).bind(3, f->model).bind(4, finite_or_null(f->flux));
    flux.bind(5, f->units).bind(6, finite_or_null(f->r2)).bind(7, finite_or_null(f->rmse));
    flux.bind(8, finite_or_null(f->p_value)).bind(9, finite_or_null(f->mdf));
    flux.bind(10, finite_or_null(f->g_factor)).bind(11, finite_or_null(f->kappa_max));
    flux.bind(12, f->n).bind(13, f->best ? 1 : 0).bind(14, f->flags);
    flux.bind(15, finite_or_null(f->se)).bind(16, finite_or_null(f->aicc));
    flux.bind(17, f->window_start_s).bind(18, f->window_end_s).run();
  }
}

RecordWriter::RecordWriter(const std::filesystem::path& db_path, const WriterParams& params)
    : path_(db_path), params_(params) {
  if (auto errors = params.validate(); !errors.empty()) {
    throw std::invalid_argument("record writer: " + errors.front());
  }
  // Open once here so a path that can never work fails at construction; any
  // later failure (on the thread) is kept in health() and retried.
  Database probe(path_);
  try {
    auto max = probe.prepare("SELECT COALESCE(MAX(id), 0) FROM events");
    if (max.step()) first_event_seq_ = static_cast<std::uint64_t>(max.column_int(0)) + 1;
  } catch (const DbError&) {
    // No events table yet (an unmigrated file): numbering starts at 1.
  }
  thread_ = std::thread([this] { run(); });
}

RecordWriter::~RecordWriter() { stop(); }

std::uint64_t RecordWriter::offer_seq(runtime::Record record) noexcept {
  const double wall =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const std::size_t kind = kind_index(record);
  const bool is_pose = kind == static_cast<std::size_t>(RecordKind::kPose);
  std::uint64_t seq = 0;
  {
    std::lock_guard lock(mutex_);
    auto refuse = [&] {
      ++stats_.kinds[kind].dropped;
      return std::uint64_t{0};
    };
    if (stopping_) return refuse();
    if (is_pose) {
      // Logging of poses pauses while the database cannot be written.
      const std::size_t n = poses_.size();
      const std::size_t cap = params_.pose_capacity;
      if (!stats_.ok || n >= cap) return refuse();
      const std::uint64_t stride = n >= cap - cap / 4 ? 4 : n >= cap / 2 ? 2 : 1;
      if (pose_offers_++ % stride != 0) return refuse();
    } else if (science_.size() + held_.size() >= params_.science_capacity) {
      return refuse();
    }
    try {
      seq = next_seq_ + 1;
      (is_pose ? poses_ : science_).push_back(Item{std::move(record), wall, seq});
      next_seq_ = seq;
      stats_.last_seq = seq;
    } catch (...) {
      return refuse();
    }
  }
  cv_.notify_one();
  return seq;
}

runtime::SinkHealth RecordWriter::health() const noexcept {
  std::lock_guard lock(mutex_);
  runtime::SinkHealth h;
  h.ok = stats_.ok;
  if (!h.ok) {
    try {
      h.error = stats_.last_error;
    } catch (...) {
      h.error.clear();
    }
  }
  h.queued = poses_.size() + science_.size() + held_.size();
  h.committed_seq = stats_.committed_seq;
  h.dropped = stats_.dropped();
  h.rows_per_s = stats_.rows_per_s;
  h.last_commit_ms = stats_.last_commit_s * 1e3;
  h.max_commit_ms = stats_.max_commit_s * 1e3;
  for (std::size_t k = 0; k < kRecordKinds; ++k) {
    h.refused[k] = stats_.kinds[k].dropped;
    h.failed[k] = stats_.kinds[k].rejected + stats_.kinds[k].lost;
  }
  return h;
}

bool RecordWriter::flush(double timeout_s) {
  std::unique_lock lock(mutex_);
  const std::uint64_t target = next_seq_;
  ++flush_waiters_;
  cv_.notify_one();
  idle_cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                    [&] { return stats_.committed_seq >= target || exited_; });
  --flush_waiters_;
  return stats_.committed_seq >= target;
}

void RecordWriter::stop(double timeout_s) {
  if (thread_.joinable()) flush(timeout_s);
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    abandon_ = true;
  }
  cv_.notify_one();
  if (thread_.joinable()) thread_.join();
  idle_cv_.notify_all();
}

WriterStats RecordWriter::stats() const {
  std::lock_guard lock(mutex_);
  WriterStats s = stats_;
  s.queued_poses = poses_.size();
  s.queued_science = science_.size() + held_.size();
  return s;
}

std::uint64_t RecordWriter::committed_locked() const {
  std::uint64_t lowest = next_seq_ + 1;
  if (!held_.empty()) lowest = std::min(lowest, held_.front().seq);
  if (!science_.empty()) lowest = std::min(lowest, science_.front().seq);
  if (!poses_.empty()) lowest = std::min(lowest, poses_.front().seq);
  if (inflight_min_seq_ != 0) lowest = std::min(lowest, inflight_min_seq_);
  return lowest - 1;
}

void RecordWriter::take_batch(std::vector<Item>& batch) {
  // Records held from a failed commit first, then science, then poses.
  const std::size_t max = params_.batch_max;
  while (!held_.empty() && batch.size() < max) {
    batch.push_back(std::move(held_.front()));
    held_.pop_front();
  }
  while (!science_.empty() && batch.size() < max) {
    batch.push_back(std::move(science_.front()));
    science_.pop_front();
  }
  while (!poses_.empty() && batch.size() < max) {
    batch.push_back(std::move(poses_.front()));
    poses_.pop_front();
  }
  std::sort(batch.begin(), batch.end(), [](const Item& a, const Item& b) { return a.seq < b.seq; });
}

void RecordWriter::commit(Statements& st, const std::vector<Item>& batch, bool science,
                          std::array<std::uint64_t, kRecordKinds>& written,
                          std::array<std::uint64_t, kRecordKinds>& rejected) {
  const bool full = science && params_.science_sync_full;
  if (full != st.sync_full) {
    st.db.exec(full ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL");
    st.sync_full = full;
  }
  Transaction tx(st.db);
  std::string first_rejection;
  for (const auto& item : batch) {
    try {
      st.write(item);
      ++written[kind_index(item.record)];
    } catch (const DbError& err) {
      st.reset_all();
      // A full disk, a lock or an I/O error fails the whole batch (SQLite may
      // already have rolled it back); the record itself being wrong (a visit
      // to a ring the database does not know) loses only that record.
      if (err.transient() || !st.db.in_transaction()) throw;
      ++rejected[kind_index(item.record)];
      if (first_rejection.empty()) first_rejection = err.what();
    }
  }
  tx.commit();
  if (!first_rejection.empty()) {
    std::uint64_t n = 0;
    for (auto r : rejected) n += r;
    spdlog::error("record writer: {} record(s) refused by the database, first: {}", n,
                  first_rejection);
  }
}

std::uint64_t RecordWriter::thin_old_poses(Statements& st) {
  if (params_.pose_full_rate_s <= 0.0 || params_.pose_keep_every <= 1) return 0;
  const double cutoff =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() -
      params_.pose_full_rate_s;
  // Small transactions, so the loop's records never wait long behind it.
  auto thin = st.db.prepare(
      "DELETE FROM poses WHERE id IN (SELECT id FROM poses WHERE wall_utc_s < ?1 AND id % ?2 != 0 "
      "LIMIT 5000)");
  std::uint64_t removed = 0;
  while (true) {
    Transaction tx(st.db);
    thin.bind(1, cutoff).bind(2, params_.pose_keep_every).run();
    const int n = st.db.changes();
    tx.commit();
    removed += static_cast<std::uint64_t>(n);
    if (n == 0) break;
    std::lock_guard lock(mutex_);
    if (stopping_ || science_.size() + poses_.size() >= params_.batch_max) break;
  }
  // A run cut short (records waiting) leaves the rest for the next interval.
  st.db.exec("PRAGMA incremental_vacuum(2000)");
  return removed;
}

void RecordWriter::maintain(Statements* st, std::chrono::steady_clock::time_point& next) {
  if (st == nullptr || SteadyClock::now() < next) return;
  next = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                  std::chrono::duration<double>(params_.maintenance_interval_s));
  try {
    const auto removed = thin_old_poses(*st);
    std::lock_guard lock(mutex_);
    stats_.poses_thinned += removed;
  } catch (const DbError& err) {
    spdlog::warn("record writer: retention skipped: {}", err.what());
  }
}

void RecordWriter::run() {
  std::unique_ptr<Statements> st;
  auto next_maintenance =
      SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                               std::chrono::duration<double>(params_.maintenance_interval_s));
  const auto interval = std::chrono::duration<double>(params_.flush_interval_s);
  double backoff_s = params_.retry_initial_s;
  auto window_start = SteadyClock::now();
  std::uint64_t window_rows = 0;
  std::vector<Item> batch;
  batch.reserve(params_.batch_max);
  while (true) {
    {
      std::unique_lock lock(mutex_);
      if (stats_.ok) {
        // Wait for a full batch, the flush interval, or stop; then take what is there.
        cv_.wait_for(lock, interval, [&] {
          const std::size_t queued = science_.size() + poses_.size();
          return stopping_ || queued >= params_.batch_max || (flush_waiters_ > 0 && queued > 0);
        });
      } else {
        cv_.wait_for(lock, std::chrono::duration<double>(backoff_s), [&] { return abandon_; });
        if (abandon_) {
          std::size_t lost = 0;
          for (auto* q : {&held_, &science_, &poses_}) {
            for (const auto& item : *q) ++stats_.kinds[kind_index(item.record)].lost;
            lost += q->size();
          }
          science_.clear();
          poses_.clear();
          held_.clear();
          stats_.committed_seq = committed_locked();
          spdlog::error("record writer: stopped with the database unwritable ({}); {} records lost",
                        stats_.last_error, lost);
          exited_ = true;
          idle_cv_.notify_all();
          return;
        }
      }
      take_batch(batch);
      if (batch.empty()) {
        stats_.committed_seq = committed_locked();
        idle_cv_.notify_all();
        if (stopping_) {
          exited_ = true;
          return;
        }
        const bool healthy = stats_.ok;
        lock.unlock();
        if (healthy) maintain(st.get(), next_maintenance);
        continue;
      }
      inflight_min_seq_ = batch.front().seq;
    }
    const bool science = std::any_of(batch.begin(), batch.end(), [](const Item& i) {
      return kind_index(i.record) != static_cast<std::size_t>(RecordKind::kPose);
    });
    const auto t0 = SteadyClock::now();
    std::array<std::uint64_t, kRecordKinds> written{};
    std::array<std::uint64_t, kRecordKinds> rejected{};
    std::optional<std::string> error;
    try {
      if (!st) st = std::make_unique<Statements>(path_, params_);
      commit(*st, batch, science, written, rejected);
    } catch (const std::exception& err) {
      // DbError, or bad_alloc: the batch stays in memory either way.
      error = err.what();
      st.reset();
    }
    const auto t1 = SteadyClock::now();
    const double dt = std::chrono::duration<double>(t1 - t0).count();
    {
      std::lock_guard lock(mutex_);
      inflight_min_seq_ = 0;
      if (error) {
        ++stats_.failed_commits;
        if (stats_.ok) {
          spdlog::error(
              "record writer: the database cannot be written, holding science records "
              "and pausing the pose log: {}",
              *error);
          // The poses queued behind the failure go too: the log pauses now.
          for (const auto& item : poses_) ++stats_.kinds[kind_index(item.record)].lost;
          poses_.clear();
        }
        stats_.ok = false;
        stats_.last_error = *error;
        // Back to the front of held_, in sequence order (all of them precede
        // what is still held, which precede everything queued). A batch of
        // poses alone keeps its last pose as the probe that is retried, so a
        // quiet robot's pose log does not stay paused once the disk is back.
        bool keep_probe = !science && held_.empty();
        for (auto it = batch.rbegin(); it != batch.rend(); ++it) {
          const bool pose = kind_index(it->record) == static_cast<std::size_t>(RecordKind::kPose);
          if (pose && !keep_probe) {
            ++stats_.kinds[kind_index(it->record)].lost;
          } else {
            held_.push_front(std::move(*it));
            keep_probe = false;
          }
        }
        backoff_s = std::min(backoff_s * 2.0, params_.retry_max_s);
      } else {
        if (!stats_.ok) {
          spdlog::info("record writer: the database is writable again after {} failed commits",
                       stats_.failed_commits);
        }
        stats_.ok = true;
        backoff_s = params_.retry_initial_s;
        std::uint64_t rows = 0;
        for (std::size_t k = 0; k < kRecordKinds; ++k) {
          stats_.kinds[k].written += written[k];
          stats_.kinds[k].rejected += rejected[k];
          rows += written[k];
        }
        ++stats_.batches;
        stats_.max_batch = std::max(stats_.max_batch, batch.size());
        stats_.last_commit_s = dt;
        stats_.max_commit_s = std::max(stats_.max_commit_s, dt);
        window_rows += rows;
        const double window_s = std::chrono::duration<double>(t1 - window_start).count();
        if (window_s >= 1.0) {
          stats_.rows_per_s = static_cast<double>(window_rows) / window_s;
          window_rows = 0;
          window_start = t1;
        }
      }
      stats_.committed_seq = committed_locked();
      idle_cv_.notify_all();
      batch.clear();
    }
    // Also between busy batches: a robot that logs poses all the time never
    // has an empty one.
    if (!error) maintain(st.get(), next_maintenance);
  }
}

}  // namespace we::db
