#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>

namespace we::db {

struct BackupSummary {
  std::int64_t pages = 0;  ///< pages copied
  std::int64_t bytes = 0;  ///< size of the copy [B]
};

/// Copies the database at `source` to `target` with SQLite's online backup
/// API, safe while the robot writes: the copy is one consistent snapshot
/// (a read transaction is held for its duration, which in WAL mode never
/// blocks the writer). Writes to `target`.part and renames it at the end, so
/// `target` is either the old file or a whole copy. Throws DbError.
BackupSummary backup_database(
    const std::filesystem::path& source, const std::filesystem::path& target,
    const std::function<void(std::int64_t done, std::int64_t total)>& progress = {});

}  // namespace we::db
