#pragma once

#include <array>
#include <chrono>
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

/// The kinds of record, in the order of runtime::Record's alternatives.
enum class RecordKind { kPose, kEvent, kVisit, kGasSample, kFlux, kRun, kRing, kSiteEdit };
inline constexpr std::size_t kRecordKinds = 8;
const char* to_string(RecordKind kind);

struct WriterParams {
  /// Poses queued at most. Beyond half of it only every second pose is
  /// accepted, beyond three quarters every fourth, so a slow disk thins the
  /// trail before it loses any of it wholesale.
  std::size_t pose_capacity = 20000;
  /// Events, visits, gas samples and fluxes held at most (queued, or kept
  /// while the database cannot be written). Poses never take this room.
  /// 200000 records is about 40 MB and, at the loop's rates, hours of closures.
  std::size_t science_capacity = 200000;
  std::size_t batch_max = 5000;   ///< records per transaction at most
  double flush_interval_s = 0.2;  ///< longest a record waits before its commit [s]
  /// Commits that carry science records run with synchronous=FULL (the WAL
  /// is fsynced before the commit returns), so a power cut loses none that
  /// was acknowledged; pose-only commits stay at NORMAL.
  bool science_sync_full = true;
  double retry_initial_s = 0.2;  ///< first wait after a failed commit [s], doubled up to ...
  double retry_max_s = 5.0;      ///< ... this [s]
  int busy_timeout_ms = 1000;    ///< SQLite's wait for another writer's lock per attempt [ms]
  /// Largest the file may grow to through this writer [MB]; 0 = as large as
  /// the disk allows. A cap keeps a runaway log from filling the robot's
  /// system disk; reaching it is handled as a full disk.
  double max_size_mb = 0.0;
  /// Retention: poses older than this keep only every pose_keep_every-th
  /// row (by id) [s]; 0 keeps every pose for ever. Science records are never
  /// thinned. Freed pages go back to the disk by incremental vacuum (on
  /// files created with auto_vacuum=INCREMENTAL, which migrate() sets).
  double pose_full_rate_s = 30.0 * 86400.0;
  int pose_keep_every = 10;
  double maintenance_interval_s = 3600.0;  ///< how often retention runs [s]

  std::vector<std::string> validate() const;
};

struct WriterStats {
  struct PerKind {
    std::uint64_t written = 0;
    std::uint64_t dropped = 0;   ///< refused by offer(): queue full, thinned, paused, stopped
    std::uint64_t rejected = 0;  ///< refused by the database (the record itself is wrong)
    std::uint64_t lost = 0;      ///< accepted, then given up (poses of a failed batch; at stop)
  };
  std::array<PerKind, kRecordKinds> kinds{};
  std::uint64_t last_seq = 0;  ///< sequence number of the last accepted record
  std::uint64_t committed_seq =
      0;  ///< every accepted record up to here is committed (or counted lost)
  std::size_t queued_poses = 0;
  std::size_t queued_science = 0;  ///< including records held for a retry
  std::uint64_t batches = 0;
  std::uint64_t failed_commits = 0;  ///< attempts that failed and were retried
  std::uint64_t poses_thinned = 0;   ///< old poses removed by retention
  std::size_t max_batch = 0;
  double last_commit_s = 0.0;
  double max_commit_s = 0.0;
  double rows_per_s = 0.0;  ///< over about the last second of commits
  bool ok = true;           ///< false while the database cannot be written
  std::string last_error;   ///< the latest database error, kept after recovery

  const PerKind& of(RecordKind kind) const { return kinds[static_cast<std::size_t>(kind)]; }
  std::uint64_t written() const;
  std::uint64_t dropped() const;  ///< dropped + rejected + lost, all kinds
};

/// The storage side of the robot loop (DESIGN.md section 4): offer() puts a
/// record into a bounded queue and returns at once; one writer thread with its
/// own connection commits them in batched transactions. The loop never waits
/// on disk. The schema must already be migrated.
///
/// Acknowledgement: every accepted record gets a sequence number (1, 2, ...);
/// `committed_seq` says that every record up to it is on disk. Science records
/// (events, visits, gas samples, fluxes) and poses queue apart, so poses never
/// push science out. When a commit fails for a reason that may pass (disk
/// full, read-only or locked file, I/O error) the batch's science records are
/// kept and retried with back-off, poses are not logged until the database
/// is writable again, and health() says why.
class RecordWriter final : public runtime::RecordSink {
 public:
  /// Throws std::invalid_argument on bad params and DbError when the file
  /// cannot be opened at all; later failures are kept and retried.
  RecordWriter(const std::filesystem::path& db_path, const WriterParams& params);
  ~RecordWriter() override;
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  bool offer(runtime::Record record) noexcept override { return offer_seq(std::move(record)) != 0; }
  /// As offer(), returning the record's sequence number, or 0 when refused.
  std::uint64_t offer_seq(runtime::Record record) noexcept;
  runtime::SinkHealth health() const noexcept override;
  std::uint64_t first_event_seq() const noexcept override { return first_event_seq_; }
  /// Waits until everything accepted so far is committed; false when that did
  /// not happen within `timeout_s` (the database is not writable).
  bool flush(double timeout_s = 30.0);
  /// Flushes (waiting at most `timeout_s`), then stops the thread; what could
  /// not be written is counted lost and logged once. Later offers are
  /// refused. Idempotent.
  void stop(double timeout_s = 10.0);
  WriterStats stats() const;

 private:
  struct Item {
    runtime::Record record;
    double wall_utc_s;
    std::uint64_t seq;
  };
  class Statements;
  void run();
  void take_batch(std::vector<Item>& batch);
  void commit(Statements& st, const std::vector<Item>& batch, bool science,
              std::array<std::uint64_t, kRecordKinds>& written,
              std::array<std::uint64_t, kRecordKinds>& rejected);
  std::uint64_t committed_locked() const;
  /// Retention: thins old poses in small transactions, then vacuums
  /// incrementally. Returns the poses removed. Throws DbError.
  std::uint64_t thin_old_poses(Statements& st);
  /// Runs retention when `next` has come (and sets the next time); never
  /// throws: a failed run is logged and tried at the next interval.
  void maintain(Statements* st, std::chrono::steady_clock::time_point& next);

  std::filesystem::path path_;
  WriterParams params_;
  std::uint64_t first_event_seq_ = 1;  ///< one past the stored events at construction
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::condition_variable idle_cv_;
  std::deque<Item> poses_;
  std::deque<Item> science_;
  std::deque<Item> held_;               // science records of a failed batch, retried first
  std::uint64_t inflight_min_seq_ = 0;  // lowest seq in the batch being committed; 0 none
  std::uint64_t next_seq_ = 0;
  std::uint64_t pose_offers_ = 0;  // for thinning
  int flush_waiters_ = 0;          // flush() calls waiting: commit what is queued now
  bool stopping_ = false;
  bool abandon_ = false;  // stop: give up on what cannot be written
  bool exited_ = false;   // the writer thread has returned
  WriterStats stats_;
  std::thread thread_;
};

}  // namespace we::db
