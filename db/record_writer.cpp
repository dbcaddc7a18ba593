#include "db/record_writer.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "db/database.hpp"

namespace we::db {

std::vector<std::string> WriterParams::validate() const {
  std::vector<std::string> errors;
  if (queue_capacity < 1) errors.push_back("queue_capacity: must be at least 1 (got 0)");
  if (batch_max < 1) errors.push_back("batch_max: must be at least 1 (got 0)");
  if (!(flush_interval_s > 0.0 && flush_interval_s <= 10.0)) {
    std::ostringstream m;
    m << "flush_interval_s: must be within (0, 10] s (got " << flush_interval_s << ")";
    errors.push_back(m.str());
  }
  return errors;
}

RecordWriter::RecordWriter(const std::filesystem::path& db_path, const WriterParams& params)
    : path_(db_path), params_(params) {
  if (auto errors = params.validate(); !errors.empty()) {
    throw std::invalid_argument("record writer: " + errors.front());
  }
  // Open once here so a bad path fails at construction, not on the thread.
  Database probe(path_);
  thread_ = std::thread([this] { run(); });
}

RecordWriter::~RecordWriter() { stop(); }

bool RecordWriter::offer(runtime::Record record) noexcept {
  const double wall =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || queue_.size() >= params_.queue_capacity) {
      ++stats_.dropped;
      return false;
    }
    try {
      queue_.push_back(Item{std::move(record), wall});
    } catch (...) {
      ++stats_.dropped;
      return false;
    }
  }
  cv_.notify_one();
  return true;
}

void RecordWriter::flush() {
  std::unique_lock lock(mutex_);
  cv_.notify_one();
  idle_cv_.wait(lock, [&] { return (queue_.empty() && !busy_) || exited_; });
}

void RecordWriter::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_one();
  if (thread_.joinable()) thread_.join();
  idle_cv_.notify_all();
}

WriterStats RecordWriter::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void RecordWriter::run() {
  Database db(path_);
  auto pose = db.prepare(
      "INSERT INTO poses (t_s, wall_utc_s, x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad, vx_mps, "
      "wz_rps, source) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
  auto event = db.prepare(
      "INSERT INTO events (t_s, wall_utc_s, level, kind, message) VALUES (?1, ?2, ?3, ?4, ?5)");
  auto run = db.prepare(
      "INSERT INTO runs (run_key, status) VALUES (?1, 'running') ON CONFLICT (run_key) DO NOTHING");
  auto run_end = db.prepare(
      "UPDATE runs SET status = ?2, ended_utc = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), message = "
      "?3 WHERE run_key = ?1");
  auto visit = db.prepare(
      "INSERT INTO ring_visits (run_id, ring_id, started_utc, status, tcp_error_m, message, "
      "visit_key) VALUES ("
      "(SELECT id FROM runs WHERE run_key = ?1), "
      "(SELECT r.id FROM rings r JOIN sites s ON r.site_id = s.id WHERE s.name = ?2 AND r.name = "
      "?3), "
      "strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?4, ?5, ?6, ?7) "
      "ON CONFLICT (visit_key) DO UPDATE SET status = excluded.status, message = excluded.message, "
      "ended_utc = CASE WHEN ?8 THEN strftime('%Y-%m-%dT%H:%M:%fZ', 'now') ELSE ended_utc END");
  auto sample = db.prepare(
      "INSERT INTO gas_samples (visit_id, analyzer, t_s, wall_utc_s, co2_ppm, ch4_ppb, n2o_ppb, "
      "h2o_ppm, "
      "cell_temperature_k, cell_pressure_pa, diag) VALUES ((SELECT id FROM ring_visits WHERE "
      "visit_key = ?1), "
      "?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
  auto flux = db.prepare(
      "INSERT INTO fluxes (visit_id, gas, model, flux, flux_units, r2, rmse, p_value, mdf, "
      "g_factor, kappa_max, n_obs, "
      "best, flags) VALUES ((SELECT id FROM ring_visits WHERE visit_key = ?1), ?2, ?3, ?4, ?5, ?6, "
      "?7, ?8, ?9, ?10, "
      "?11, ?12, ?13, ?14)");
  const auto interval = std::chrono::duration<double>(params_.flush_interval_s);
  std::vector<Item> batch;
  batch.reserve(params_.batch_max);
  while (true) {
    {
      std::unique_lock lock(mutex_);
      // Wait for a full batch, the flush interval, or stop; then take what is there.
      cv_.wait_for(lock, interval, [&] { return stopping_ || queue_.size() >= params_.batch_max; });
      if (queue_.empty()) {
        if (stopping_) exited_ = true;
        idle_cv_.notify_all();
        if (stopping_) return;
        continue;
      }
      const std::size_t n = std::min(queue_.size(), params_.batch_max);
      for (std::size_t i = 0; i < n; ++i) {
        batch.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
      busy_ = true;
    }
    const auto t0 = std::chrono::steady_clock::now();
    WriterStats done;
    std::uint64_t failed = 0;
    auto opt = [](double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; };
    try {
      Transaction tx(db);
      for (const auto& item : batch) {
        // One bad record (say a visit to a ring the database does not know)
        // is logged and counted; the rest of the batch still commits.
        try {
          if (const auto* p = std::get_if<runtime::PoseRecord>(&item.record)) {
            pose.bind(1, p->t_s).bind(2, item.wall_utc_s).bind(3, p->x).bind(4, p->y).bind(5, p->z);
            pose.bind(6, p->roll).bind(7, p->pitch).bind(8, p->yaw).bind(9, p->vx).bind(10, p->wz);
            pose.bind(11, p->source);
            pose.run();
            ++done.poses_written;
          } else if (const auto* e = std::get_if<runtime::EventRecord>(&item.record)) {
            event.bind(1, e->event.sim_time_s)
                .bind(2, item.wall_utc_s)
                .bind(3, runtime::to_string(e->event.level));
            event.bind(4, e->event.kind).bind(5, e->event.message);
            event.run();
            ++done.events_written;
          } else if (const auto* v = std::get_if<runtime::VisitRecord>(&item.record)) {
            run.bind(1, v->run_key).run();
            visit.bind(1, v->run_key)
                .bind(2, v->site)
                .bind(3, v->ring)
                .bind(4, v->status)
                .bind(5, v->tcp_error_m);
            visit.bind(6, v->message).bind(7, v->visit_key).bind(8, v->final ? 1 : 0);
            visit.run();
            if (v->final)
              run_end.bind(1, v->run_key)
                  .bind(2, v->status == "done" ? "completed" : "failed")
                  .bind(3, v->message)
                  .run();
            ++done.visits_written;
          } else if (const auto* g = std::get_if<runtime::GasSampleRecord>(&item.record)) {
            sample.bind(1, g->visit_key)
                .bind(2, g->analyzer)
                .bind(3, g->t_s)
                .bind(4, item.wall_utc_s);
            sample.bind(5, opt(g->co2_ppm))
                .bind(6, opt(g->ch4_ppb))
                .bind(7, opt(g->n2o_ppb))
                .bind(8, opt(g->h2o_ppm));
            sample.bind(9, g->cell_temperature_k).bind(10, g->cell_pressure_pa).bind(11, g->diag);
            sample.run();
            ++done.gas_samples_written;
          } else if (const auto* f = std::get_if<runtime::FluxRecord>(&item.record)) {
            flux.bind(1, f->visit_key)
                .bind(2, f->gas)
                .bind(3, f->model)
                .bind(4, opt(f->flux))
                .bind(5, f->units);
            flux.bind(6, opt(f->r2))
                .bind(7, opt(f->rmse))
                .bind(8, opt(f->p_value))
                .bind(9, opt(f->mdf));
            flux.bind(10, opt(f->g_factor))
                .bind(11, opt(f->kappa_max))
                .bind(12, f->n)
                .bind(13, f->best ? 1 : 0);
            flux.bind(14, f->flags);
            flux.run();
            ++done.fluxes_written;
          }
        } catch (const DbError& err) {
          ++failed;
          spdlog::error("record writer: record lost: {}", err.what());
          for (auto* st : {&pose, &event, &run, &run_end, &visit, &sample, &flux}) st->reset();
        }
      }
      tx.commit();
    } catch (const DbError& err) {
      spdlog::error("record writer: batch of {} records lost: {}", batch.size(), err.what());
      failed = batch.size();
      done = WriterStats{};
    }
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    {
      std::lock_guard lock(mutex_);
      stats_.poses_written += done.poses_written;
      stats_.events_written += done.events_written;
      stats_.visits_written += done.visits_written;
      stats_.gas_samples_written += done.gas_samples_written;
      stats_.fluxes_written += done.fluxes_written;
      stats_.failed += failed;
      ++stats_.batches;
      stats_.max_batch = std::max(stats_.max_batch, batch.size());
      stats_.max_commit_s = std::max(stats_.max_commit_s, dt);
      busy_ = false;
      if (queue_.empty()) idle_cv_.notify_all();
    }
    batch.clear();
  }
}

}  // namespace we::db
