#include "db/user_repository.hpp"

#include <stdexcept>

namespace we::db {

namespace {

constexpr const char* kUserColumns =
    "SELECT id, name, password_hash, role, created_utc FROM users ";

UserRow read_user(Statement& st) {
  UserRow u;
  u.id = st.column_int(0);
  u.name = st.column_text(1);
  u.password_hash = st.column_text(2);
  // The schema's CHECK admits only the three names.
  u.role = parse_role(st.column_text(3)).value_or(Role::kViewer);
  u.created_utc = st.column_text(4);
  return u;
}

constexpr const char* kTokenColumns =
    "SELECT t.id, t.user_id, t.created_utc, t.expires_utc, t.revoked, t.kind, t.label, "
    "coalesce(t.last_used_utc, ''), u.name FROM tokens t JOIN users u ON t.user_id = u.id ";

TokenRow read_token(Statement& st) {
  TokenRow t;
  t.id = st.column_int(0);
  t.user_id = st.column_int(1);
  t.created_utc = st.column_text(2);
  t.expires_utc = st.column_text(3);
  t.revoked = st.column_int(4) != 0;
  t.kind = st.column_text(5) == "session" ? TokenKind::kSession : TokenKind::kScript;
  t.label = st.column_text(6);
  t.last_used_utc = st.column_text(7);
  t.user_name = st.column_text(8);
  return t;
}

}  // namespace

const char* to_string(TokenKind kind) { return kind == TokenKind::kSession ? "session" : "script"; }

const char* to_string(Role role) {
  switch (role) {
    case Role::kViewer:
      return "viewer";
    case Role::kOperator:
      return "operator";
    case Role::kAdmin:
      return "admin";
  }
  return "viewer";
}

std::optional<Role> parse_role(const std::string& name) {
  for (Role r : {Role::kViewer, Role::kOperator, Role::kAdmin})
    if (name == to_string(r)) return r;
  return std::nullopt;
}

std::optional<std::int64_t> UserRepository::add(const std::string& name,
                                                const std::string& password_hash, Role role) {
  if (name.empty()) throw std::invalid_argument("users: a user needs a name");
  if (password_hash.empty())
    throw std::invalid_argument("users: user '" + name + "' needs a password hash");
  auto st = db_.prepare(
      "INSERT INTO users (name, password_hash, role) VALUES (?1, ?2, ?3) "
      "ON CONFLICT (name) DO NOTHING");
  st.bind(1, name).bind(2, password_hash).bind(3, to_string(role)).run();
  if (db_.changes() == 0) return std::nullopt;
  return db_.last_insert_rowid();
}

std::optional<UserRow> UserRepository::find(const std::string& name) {
  auto st = db_.prepare(std::string(kUserColumns) + "WHERE name = ?1");
  st.bind(1, name);
  if (!st.step()) return std::nullopt;
  return read_user(st);
}

std::vector<UserRow> UserRepository::list() {
  auto st = db_.prepare(std::string(kUserColumns) + "ORDER BY name");
  std::vector<UserRow> users;
  while (st.step()) users.push_back(read_user(st));
  return users;
}

bool UserRepository::set_role(const std::string& name, Role role) {
  db_.prepare("UPDATE users SET role = ?2 WHERE name = ?1")
      .bind(1, name)
      .bind(2, to_string(role))
      .run();
  return db_.changes() == 1;
}

bool UserRepository::set_password_hash(const std::string& name, const std::string& password_hash) {
  if (password_hash.empty())
    throw std::invalid_argument("users: user '" + name + "' needs a password hash");
  db_.prepare("UPDATE users SET password_hash = ?2 WHERE name = ?1")
      .bind(1, name)
      .bind(2, password_hash)
      .run();
  return db_.changes() == 1;
}

bool UserRepository::remove(const std::string& name) {
  db_.prepare("DELETE FROM users WHERE name = ?1").bind(1, name).run();
  return db_.changes() == 1;
}

std::int64_t UserRepository::count() {
  auto st = db_.prepare("SELECT count(*) FROM users");
  st.step();
  return st.column_int(0);
}

std::int64_t UserRepository::add_token(std::int64_t user_id, const std::string& token_hash,
                                       double expires_unix_s, TokenKind kind,
                                       const std::string& label) {
  if (token_hash.empty()) throw std::invalid_argument("users: a token needs its hash");
  db_.prepare(
         "INSERT INTO tokens (user_id, token_hash, expires_utc, kind, label) "
         "VALUES (?1, ?2, strftime('%Y-%m-%dT%H:%M:%fZ', ?3, 'unixepoch'), ?4, ?5)")
      .bind(1, user_id)
      .bind(2, token_hash)
      .bind(3, expires_unix_s)
      .bind(4, to_string(kind))
      .bind(5, label)
      .run();
  return db_.last_insert_rowid();
}

std::optional<TokenOwner> UserRepository::find_token(const std::string& token_hash,
                                                     double now_unix_s) {
  auto st = db_.prepare(
      "SELECT u.id, u.name, u.password_hash, u.role, u.created_utc, t.id, t.kind, "
      "(julianday(t.expires_utc) - 2440587.5) * 86400.0 FROM tokens t "
      "JOIN users u ON t.user_id = u.id WHERE t.token_hash = ?1 AND t.revoked = 0 "
      "AND julianday(t.expires_utc) > julianday(?2, 'unixepoch')");
  st.bind(1, token_hash).bind(2, now_unix_s);
  if (!st.step()) return std::nullopt;
  TokenOwner owner;
  owner.user = read_user(st);
  owner.token_id = st.column_int(5);
  owner.kind = st.column_text(6) == "session" ? TokenKind::kSession : TokenKind::kScript;
  owner.expires_unix_s = st.column_double(7);
  return owner;
}

std::optional<UserRow> UserRepository::user_of_token(const std::string& token_hash,
                                                     double now_unix_s) {
  auto owner = find_token(token_hash, now_unix_s);
  if (!owner) return std::nullopt;
  return std::move(owner->user);
}

std::optional<TokenRow> UserRepository::token(std::int64_t token_id) {
  auto st = db_.prepare(std::string(kTokenColumns) + "WHERE t.id = ?1");
  st.bind(1, token_id);
  if (!st.step()) return std::nullopt;
  return read_token(st);
}

std::vector<TokenRow> UserRepository::tokens_of(std::int64_t user_id) {
  auto st = db_.prepare(std::string(kTokenColumns) + "WHERE t.user_id = ?1 ORDER BY t.id");
  st.bind(1, user_id);
  std::vector<TokenRow> tokens;
  while (st.step()) tokens.push_back(read_token(st));
  return tokens;
}

std::vector<TokenRow> UserRepository::all_tokens() {
  auto st = db_.prepare(std::string(kTokenColumns) + "ORDER BY t.id DESC");
  std::vector<TokenRow> tokens;
  while (st.step()) tokens.push_back(read_token(st));
  return tokens;
}

void UserRepository::touch_token(std::int64_t token_id, double now_unix_s) {
  db_.prepare(
         "UPDATE tokens SET last_used_utc = strftime('%Y-%m-%dT%H:%M:%fZ', ?2, 'unixepoch') "
         "WHERE id = ?1")
      .bind(1, token_id)
      .bind(2, now_unix_s)
      .run();
}

int UserRepository::revoke_tokens_of(std::int64_t user_id) {
  db_.prepare("UPDATE tokens SET revoked = 1 WHERE user_id = ?1 AND revoked = 0")
      .bind(1, user_id)
      .run();
  return db_.changes();
}

bool UserRepository::revoke_token(std::int64_t token_id) {
  db_.prepare("UPDATE tokens SET revoked = 1 WHERE id = ?1 AND revoked = 0")
      .bind(1, token_id)
      .run();
  return db_.changes() == 1;
}

int UserRepository::purge_expired_tokens(double now_unix_s) {
  db_.prepare("DELETE FROM tokens WHERE julianday(expires_utc) <= julianday(?1, 'unixepoch')")
      .bind(1, now_unix_s)
      .run();
  return db_.changes();
}

}  // namespace we::db
