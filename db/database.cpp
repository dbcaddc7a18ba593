#include "db/database.hpp"

#include <sqlite3.h>

namespace we::db {

namespace {
[[noreturn]] void fail(sqlite3* db, const std::filesystem::path& path, std::string_view what) {
  throw DbError(
      path.string() + ": " + std::string(what) + ": " + (db ? sqlite3_errmsg(db) : "out of memory"),
      db ? sqlite3_extended_errcode(db) : SQLITE_NOMEM);
}
}  // namespace

bool DbError::transient() const noexcept {
  switch (code_ & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_CANTOPEN:
    case SQLITE_NOMEM:
    case SQLITE_PROTOCOL:
      return true;
    default:
      return false;
  }
}

Database::Database(const std::filesystem::path& path, int busy_timeout_ms, Mode mode)
    : path_(path) {
  const int flags = (mode == Mode::kReadOnly ? SQLITE_OPEN_READONLY
                                             : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) |
                    SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    const int code = db_ ? sqlite3_extended_errcode(db_) : SQLITE_NOMEM;
    sqlite3_close(db_);
    db_ = nullptr;
    throw DbError(path.string() + ": cannot open database: " + msg, code);
  }
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, busy_timeout_ms);
  // A reader must not try to change the journal mode of a file it cannot write.
  if (mode == Mode::kReadWrite) exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
  exec("PRAGMA foreign_keys=ON;");
}

Database::~Database() {
  if (db_) sqlite3_close_v2(db_);
}

Database::Database(Database&& other) noexcept : path_(std::move(other.path_)), db_(other.db_) {
  other.db_ = nullptr;
}

void Database::exec(std::string_view sql) {
  char* err = nullptr;
  const std::string s(sql);
  if (sqlite3_exec(db_, s.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw DbError(path_.string() + ": " + msg + " (in: " + s.substr(0, 80) + ")",
                  sqlite3_extended_errcode(db_));
  }
}

Statement Database::prepare(std::string_view sql) { return Statement(*this, sql); }

int Database::user_version() {
  auto st = prepare("PRAGMA user_version");
  st.step();
  return static_cast<int>(st.column_int(0));
}

std::int64_t Database::last_insert_rowid() { return sqlite3_last_insert_rowid(db_); }
bool Database::in_transaction() { return sqlite3_get_autocommit(db_) == 0; }
int Database::changes() { return sqlite3_changes(db_); }

Statement::Statement(Database& db, std::string_view sql) : db_(&db) {
  if (sqlite3_prepare_v2(db.raw(), sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr) !=
      SQLITE_OK) {
    fail(db.raw(), db.path(), "cannot prepare '" + std::string(sql.substr(0, 80)) + "'");
  }
}

Statement::~Statement() {
  if (stmt_) sqlite3_finalize(stmt_);
}

Statement::Statement(Statement&& other) noexcept : db_(other.db_), stmt_(other.stmt_) {
  other.stmt_ = nullptr;
}

Statement& Statement::bind(int index, double v) {
  if (sqlite3_bind_double(stmt_, index, v) != SQLITE_OK) fail(db_->raw(), db_->path(), "bind");
  return *this;
}

Statement& Statement::bind(int index, std::int64_t v) {
  if (sqlite3_bind_int64(stmt_, index, v) != SQLITE_OK) fail(db_->raw(), db_->path(), "bind");
  return *this;
}

Statement& Statement::bind(int index, std::string_view v) {
  if (sqlite3_bind_text(stmt_, index, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT) !=
      SQLITE_OK) {
    fail(db_->raw(), db_->path(), "bind");
  }
  return *this;
}

Statement& Statement::bind_null(int index) {
  if (sqlite3_bind_null(stmt_, index) != SQLITE_OK) fail(db_->raw(), db_->path(), "bind");
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db_->raw(), db_->path(), std::string("step '") + sqlite3_sql(stmt_) + "'");
}

void Statement::run() {
  while (step()) {
  }
  reset();
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

double Statement::column_double(int i) { return sqlite3_column_double(stmt_, i); }
std::int64_t Statement::column_int(int i) { return sqlite3_column_int64(stmt_, i); }
bool Statement::column_is_null(int i) { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
std::optional<double> Statement::column_optional_double(int i) {
  return column_is_null(i) ? std::nullopt : std::optional<double>(column_double(i));
}
std::string Statement::column_text(int i) {
  const auto* p = sqlite3_column_text(stmt_, i);
  return p ? std::string(reinterpret_cast<const char*>(p),
                         static_cast<std::size_t>(sqlite3_column_bytes(stmt_, i)))
           : std::string();
}

Transaction::Transaction(Database& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  if (!done_) {
    try {
      db_.exec("ROLLBACK");
    } catch (const DbError&) {
      // Nothing more can be done in a destructor; the connection stays usable.
    }
  }
}

void Transaction::commit() {
  db_.exec("COMMIT");
  done_ = true;
}

}  // namespace we::db
