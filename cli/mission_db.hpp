#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "db/record_writer.hpp"
#include "robot/site/site.hpp"

namespace we::server {

/// The database of a simulated mission: migrated, the site stored, the
/// robot's records through a RecordWriter, each record the writer
/// acknowledged counted by kind (independently of the writer's own stats),
/// and a full disk made for real: the writer's file is capped (64 MB above
/// its size at the start, or the configured max_size_mb when lower) and
/// another connection fills the file up to the cap, then frees it.
class MissionDb final : public runtime::RecordSink {
 public:
  /// Throws db::DbError or std::invalid_argument when the file cannot be used.
  /// `disk_full_room`: cap the file for a disk_full fault (else the
  /// configured cap stands and a disk_full fault fills up to it).
  MissionDb(const std::filesystem::path& path, const site::Site& site, db::WriterParams params,
            bool disk_full_room = true);
  ~MissionDb() override;

  bool offer(runtime::Record record) noexcept override;
  runtime::SinkHealth health() const noexcept override { return writer_->health(); }
  std::uint64_t first_event_seq() const noexcept override { return writer_->first_event_seq(); }

  /// Fills the file up to the writer's cap (on) or frees what was filled
  /// (off). The writer commits on the wall clock and a lockstep run is
  /// 100x faster, so before freeing it waits (at most 10 s of wall time)
  /// until the writer has tried to commit what came while the file was
  /// full; returns "" when a commit failed, else that none did (the pages
  /// had room).
  std::string set_disk_full(bool on);
  /// Commits the database refused so far (a full file, a lock).
  std::uint64_t failed_commits() const { return writer_->stats().failed_commits; }
  /// Frees a filled disk, flushes and stops the writer, then checks the
  /// file: every gas sample, flux and event the writer accepted is a row,
  /// none was refused. "" when so, else what is missing. Done once; later
  /// calls return the first answer.
  std::string audit();
  const std::filesystem::path& path() const { return path_; }
  std::uint64_t dropped() const;

 private:
  std::filesystem::path path_;
  double cap_mb_ = 0.0;
  std::unique_ptr<db::RecordWriter> writer_;
  bool filled_ = false;
  std::uint64_t failed_at_fill_ = 0;
  std::optional<std::string> audit_;
  std::array<std::atomic<std::uint64_t>, db::kRecordKinds> accepted_{};
  std::array<std::atomic<std::uint64_t>, db::kRecordKinds> refused_{};
};

}  // namespace we::server
