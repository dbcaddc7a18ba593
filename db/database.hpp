#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace we::db {

/// A failed SQLite call: the message carries the database path, the SQL
/// context and SQLite's own message.
class DbError : public std::runtime_error {
 public:
  explicit DbError(const std::string& what, int code = 0) : std::runtime_error(what), code_(code) {}
  /// SQLite's extended result code (0 when the error is not SQLite's own).
  int code() const noexcept { return code_; }
  /// The database cannot be written for now (disk full, read-only file,
  /// locked by another process, I/O error): retrying later may succeed. A
  /// constraint or type error is not transient: the record is wrong.
  bool transient() const noexcept;

 private:
  int code_;
};

class Statement;

/// One SQLite connection with the project's settings: WAL journal,
/// synchronous=NORMAL (committed data survives a crash of the process; the
/// last commits may roll back on power loss), foreign keys on, a busy timeout.
class Database {
 public:
  enum class Mode { kReadWrite, kReadOnly };
  /// Opens the file, creating it when read-write. Throws DbError.
  explicit Database(const std::filesystem::path& path, int busy_timeout_ms = 5000,
                    Mode mode = Mode::kReadWrite);
  ~Database();
  Database(Database&& other) noexcept;
  Database& operator=(Database&&) = delete;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  /// Runs one or more statements without results. Throws DbError.
  void exec(std::string_view sql);
  Statement prepare(std::string_view sql);
  int user_version();
  std::int64_t last_insert_rowid();
  /// Inside BEGIN ... COMMIT (false after SQLite rolled a failed one back).
  bool in_transaction();
  /// Rows the last INSERT/UPDATE/DELETE changed.
  int changes();
  const std::filesystem::path& path() const { return path_; }
  sqlite3* raw() { return db_; }

 private:
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

/// A prepared statement; bind indices start at 1, column indices at 0.
class Statement {
 public:
  Statement(Database& db, std::string_view sql);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&&) = delete;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, double v);
  Statement& bind(int index, std::int64_t v);
  Statement& bind(int index, int v) { return bind(index, static_cast<std::int64_t>(v)); }
  Statement& bind(int index, std::string_view v);
  Statement& bind_null(int index);
  Statement& bind(int index, const std::optional<double>& v) {
    return v ? bind(index, *v) : bind_null(index);
  }
  Statement& bind(int index, const std::optional<std::int64_t>& v) {
    return v ? bind(index, *v) : bind_null(index);
  }
  /// Binds NULL for an empty string: a filter left unset ("?1 IS NULL OR ...").
  Statement& bind_or_null(int index, std::string_view v) {
    return v.empty() ? bind_null(index) : bind(index, v);
  }

  /// Steps once: true when a row is available. Throws DbError on failure.
  bool step();
  /// Steps until done (for INSERT/UPDATE). Throws DbError.
  void run();
  void reset();

  double column_double(int i);
  std::int64_t column_int(int i);
  std::string column_text(int i);
  bool column_is_null(int i);
  std::optional<double> column_optional_double(int i);

 private:
  Database* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

/// BEGIN IMMEDIATE ... COMMIT, rolled back if not committed.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

}  // namespace we::db
