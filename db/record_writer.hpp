#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "robot/runtime/types.hpp"

namespace we::db {

struct WriterParams {
  std::size_t queue_capacity = 20000;  ///< records held in memory before offer() drops
  std::size_t batch_max = 1000;        ///< records per transaction at most
  double flush_interval_s = 0.2;       ///< longest a record waits before its commit [s]

  std::vector<std::string> validate() const;
};

struct WriterStats {
  std::uint64_t poses_written = 0;
  std::uint64_t events_written = 0;
  std::uint64_t gas_samples_written = 0;
  std::uint64_t fluxes_written = 0;
  std::uint64_t visits_written = 0;
  std::uint64_t dropped = 0;  ///< refused by offer() because the queue was full
  std::uint64_t failed = 0;   ///< lost to a database error (logged)
  std::uint64_t batches = 0;
  std::size_t max_batch = 0;
  double max_commit_s = 0.0;
};

/// The storage side of the robot loop (DESIGN.md section 4): offer() puts a
/// record into a bounded queue and returns at once; one writer thread with its
/// own connection commits them in batched transactions. The loop never waits
/// on disk. The schema must already be migrated.
class RecordWriter final : public runtime::RecordSink {
 public:
  /// Opens its own connection. Throws DbError or std::invalid_argument.
  RecordWriter(const std::filesystem::path& db_path, const WriterParams& params);
  ~RecordWriter() override;
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  bool offer(runtime::Record record) noexcept override;
  /// Blocks until everything offered so far is committed.
  void flush();
  /// Flushes and stops the thread; later offers are dropped. Idempotent.
  void stop();
  WriterStats stats() const;

 private:
  struct Item {
    runtime::Record record;
    double wall_utc_s;
  };
  void run();

  std::filesystem::path path_;
  WriterParams params_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::condition_variable idle_cv_;
  std::deque<Item> queue_;
  bool stopping_ = false;
  bool busy_ = false;
  bool exited_ = false;  // the writer thread has returned
  WriterStats stats_;
  std::thread thread_;
};

}  // namespace we::db
