#include "db/history_reader.hpp"

#include <spdlog/spdlog.h>

#include <memory>

#include "db/database.hpp"

namespace we::db {

HistoryReader::HistoryReader(std::filesystem::path path, std::size_t max_queued)
    : path_(std::move(path)), max_queued_(max_queued) {
  thread_ = std::thread([this] { run(); });
}

HistoryReader::~HistoryReader() { stop(); }

bool HistoryReader::submit(Job job) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ || jobs_.size() >= max_queued_) return false;
    jobs_.push_back(std::move(job));
  }
  cv_.notify_one();
  return true;
}

void HistoryReader::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_one();
  if (thread_.joinable()) thread_.join();
}

void HistoryReader::run() {
  std::unique_ptr<Database> db;
  while (true) {
    Job job;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
      if (jobs_.empty()) return;
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    std::string error;
    if (!db) {
      try {
        db = std::make_unique<Database>(path_, 2000, Database::Mode::kReadOnly);
      } catch (const DbError& e) {
        error = e.what();
      }
    }
    try {
      job(db.get(), error);
    } catch (const DbError& e) {
      // The job's own errors are its to report; one that escapes drops the
      // connection, which the next job opens afresh.
      spdlog::error("history reader: {}", e.what());
      db.reset();
    } catch (const std::exception& e) {
      spdlog::error("history reader: a job failed: {}", e.what());
    }
  }
}

}  // namespace we::db
