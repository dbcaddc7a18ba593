#pragma once

#include "db/database.hpp"

namespace we::db {

/// The schema version this build writes (PRAGMA user_version).
int latest_schema_version();

/// Brings the file up to latest_schema_version(): each numbered migration
/// runs in its own transaction that also sets user_version, so a crash leaves
/// the file at a whole version. Returns the version now in the file. Throws
/// DbError when the file is newer than this build or a migration fails.
int migrate(Database& db);
/// As migrate(), stopping at `target` (tests build files of earlier versions
/// with it). A file already past `target` is left alone.
int migrate_to(Database& db, int target);

/// For readers (export, backup): throws DbError naming the file when it is
/// not a WetExplorer database (no schema version, or not our tables) or when
/// its version is not latest_schema_version().
void require_current_schema(Database& db);

}  // namespace we::db
