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
  const double wall = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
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
      "INSERT INTO poses (t_s, wall_utc_s, x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad, vx_mps, wz_rps, source) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
  auto event = db.prepare(
      "INSERT INTO events (t_s, wall_utc_s, level, kind, message) VALUES (?1, ?2, ?3, ?4, ?5)");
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
    std::uint64_t poses = 0;
    std::uint64_t events = 0;
    std::uint64_t failed = 0;
    try {
      Transaction tx(db);
      for (const auto& item : batch) {
        if (const auto* p = std::get_if<runtime::PoseRecord>(&item.record)) {
          pose.bind(1, p->t_s).bind(2, item.wall_utc_s).bind(3, p->x).bind(4, p->y).bind(5, p->z);
          pose.bind(6, p->roll).bind(7, p->pitch).bind(8, p->yaw).bind(9, p->vx).bind(10, p->wz);
          pose.bind(11, p->source);
          pose.run();
          ++poses;
        } else if (const auto* e = std::get_if<runtime::EventRecord>(&item.record)) {
          event.bind(1, e->event.sim_time_s).bind(2, item.wall_utc_s).bind(3, runtime::to_string(e->event.level));
          event.bind(4, e->event.kind).bind(5, e->event.message);
          event.run();
          ++events;
        }
      }
      tx.commit();
    } catch (const DbError& err) {
      spdlog::error("record writer: batch of {} records lost: {}", batch.size(), err.what());
      failed = batch.size();
      poses = events = 0;
      pose.reset();
      event.reset();
    }
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    {
      std::lock_guard lock(mutex_);
      stats_.poses_written += poses;
      stats_.events_written += events;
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
