#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "db/database.hpp"

namespace we::db::test_util {

/// The first column of the first row of `sql` (a count, a pragma's value).
inline std::int64_t count(Database& db, const std::string& sql) {
  auto st = db.prepare(sql);
  st.step();
  return st.column_int(0);
}

/// As above, on a connection of its own to `path`.
inline std::int64_t count(const std::filesystem::path& path, const std::string& sql) {
  Database db(path);
  return count(db, sql);
}

}  // namespace we::db::test_util
