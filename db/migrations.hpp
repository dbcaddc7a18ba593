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

}  // namespace we::db
