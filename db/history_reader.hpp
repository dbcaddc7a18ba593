#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace we::db {

class Database;

/// Runs the server's database reads on its own thread with its own
/// read-only connection, so no io thread ever waits on SQLite. A job gets the
/// connection, or nullptr and the reason when the file cannot be opened; it
/// replies by itself (posting its result back to its session). The queue is
/// bounded: submit() refuses beyond `max_queued` (the handler answers 503).
class HistoryReader {
 public:
  using Job = std::function<void(Database* db, const std::string& error)>;

  explicit HistoryReader(std::filesystem::path path, std::size_t max_queued = 32);
  ~HistoryReader();
  HistoryReader(const HistoryReader&) = delete;
  HistoryReader& operator=(const HistoryReader&) = delete;

  /// False when the queue is full or the reader stopped; the job is dropped.
  bool submit(Job job);
  /// Runs the jobs already queued, then joins. Idempotent.
  void stop();

 private:
  void run();

  std::filesystem::path path_;
  std::size_t max_queued_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace we::db
