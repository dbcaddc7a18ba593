#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/database.hpp"

namespace we::db {

enum class Role { kViewer, kOperator, kAdmin };
const char* to_string(Role role);
/// "viewer", "operator" or "admin"; empty otherwise.
std::optional<Role> parse_role(const std::string& name);

struct UserRow {
  std::int64_t id = 0;
  std::string name;
  std::string password_hash;  ///< as the login code made it (an Argon2id string); never a password
  Role role = Role::kViewer;
  std::string created_utc;
};

/// A browser's login session (sent as a cookie) or a script's token (sent
/// as a Bearer header).
enum class TokenKind { kSession, kScript };
const char* to_string(TokenKind kind);

struct TokenRow {
  std::int64_t id = 0;
  std::int64_t user_id = 0;
  std::string created_utc;
  std::string expires_utc;
  bool revoked = false;
  TokenKind kind = TokenKind::kScript;
  std::string label;          ///< for people ("field laptop", "login from 192.168.4.20")
  std::string last_used_utc;  ///< "" when never used
  std::string user_name;
};

/// A live token and whose it is.
struct TokenOwner {
  UserRow user;
  std::int64_t token_id = 0;
  TokenKind kind = TokenKind::kScript;
  double expires_unix_s = 0.0;  ///< UTC [s since 1970]
};

/// Users and their API tokens. Only hashes are stored: the password hash the
/// login code computed, and a hash of each token (the token itself is shown
/// once, when it is made). Throws DbError; expected outcomes (a name taken,
/// a token unknown or expired) come back as values.
class UserRepository {
 public:
  explicit UserRepository(Database& db) : db_(db) {}

  /// The new user's id, or empty when the name is taken. Throws
  /// std::invalid_argument for an empty name or hash.
  std::optional<std::int64_t> add(const std::string& name, const std::string& password_hash,
                                  Role role);
  std::optional<UserRow> find(const std::string& name);
  std::vector<UserRow> list();
  /// False when there is no such user.
  bool set_role(const std::string& name, Role role);
  bool set_password_hash(const std::string& name, const std::string& password_hash);
  /// Removes the user and (by the foreign key) its tokens; false when unknown.
  bool remove(const std::string& name);

  /// How many users there are (none: the server offers its first-start setup).
  std::int64_t count();

  /// Stores a token's hash for `user_id`, valid until `expires_unix_s`.
  std::int64_t add_token(std::int64_t user_id, const std::string& token_hash, double expires_unix_s,
                         TokenKind kind = TokenKind::kScript, const std::string& label = "");
  /// The live token with this hash (neither revoked nor expired at
  /// `now_unix_s`) and its user; empty otherwise.
  std::optional<TokenOwner> find_token(const std::string& token_hash, double now_unix_s);
  /// find_token's user.
  std::optional<UserRow> user_of_token(const std::string& token_hash, double now_unix_s);
  std::optional<TokenRow> token(std::int64_t token_id);
  std::vector<TokenRow> tokens_of(std::int64_t user_id);
  /// Every user's tokens, revoked and expired ones included, newest first.
  std::vector<TokenRow> all_tokens();
  /// Marks the token used at `now_unix_s`.
  void touch_token(std::int64_t token_id, double now_unix_s);
  bool revoke_token(std::int64_t token_id);
  /// Revokes every live token of a user (a password or role change, a
  /// removal); returns how many.
  int revoke_tokens_of(std::int64_t user_id);
  /// Deletes tokens that expired before `now_unix_s`; returns how many.
  int purge_expired_tokens(double now_unix_s);

 private:
  Database& db_;
};

}  // namespace we::db
