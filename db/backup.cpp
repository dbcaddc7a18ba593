#include "db/backup.hpp"

#include <sqlite3.h>

#include <system_error>

#include "db/database.hpp"
#include "db/migrations.hpp"

namespace we::db {

BackupSummary backup_database(
    const std::filesystem::path& source, const std::filesystem::path& target,
    const std::function<void(std::int64_t done, std::int64_t total)>& progress) {
  if (!std::filesystem::is_regular_file(source))
    throw DbError(source.string() + ": no such database file");
  Database src(source, 5000, Database::Mode::kReadOnly);
  require_current_schema(src);
  const std::filesystem::path part = target.string() + ".part";
  std::error_code ec;
  std::filesystem::remove(part, ec);
  BackupSummary summary;
  {
    Database dst(part);
    // One snapshot for the whole copy: without this read transaction every
    // commit of the robot's writer would restart the backup from page 1.
    src.exec("BEGIN");
    src.exec("SELECT count(*) FROM sqlite_schema");
    sqlite3_backup* b = sqlite3_backup_init(dst.raw(), "main", src.raw(), "main");
    if (b == nullptr)
      throw DbError(part.string() + ": cannot start the backup: " + sqlite3_errmsg(dst.raw()),
                    sqlite3_extended_errcode(dst.raw()));
    int rc = SQLITE_OK;
    while (rc == SQLITE_OK || rc == SQLITE_BUSY || rc == SQLITE_LOCKED) {
      rc = sqlite3_backup_step(b, 1024);
      if (progress)
        progress(sqlite3_backup_pagecount(b) - sqlite3_backup_remaining(b),
                 sqlite3_backup_pagecount(b));
      if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) sqlite3_sleep(20);
    }
    summary.pages = sqlite3_backup_pagecount(b);
    sqlite3_backup_finish(b);
    src.exec("COMMIT");
    if (rc != SQLITE_DONE)
      throw DbError(part.string() + ": backup failed: " + sqlite3_errstr(rc), rc);
    auto check = dst.prepare("PRAGMA integrity_check");
    check.step();
    if (check.column_text(0) != "ok")
      throw DbError(part.string() +
                    ": the copy fails its integrity check: " + check.column_text(0));
  }  // closing the last connection folds the copy's WAL back into its file
  std::filesystem::rename(part, target, ec);
  if (ec) throw DbError(target.string() + ": cannot move the copy into place: " + ec.message());
  summary.bytes = static_cast<std::int64_t>(std::filesystem::file_size(target));
  return summary;
}

}  // namespace we::db
