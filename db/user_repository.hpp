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

struct TokenRow {
  std::int64_t id = 0;
  std::int64_t user_id = 0;
  std::string created_utc;
  std::string expires_utc;
  bool revoked = false;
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

  /// Stores a token's hash for `user_id`, valid until `expires_unix_s`.
  std::int64_t add_token(std::int64_t user_id, const std::string& token_hash,
                         double expires_unix_s);
  /// The user a token hash belongs to while it is neither revoked nor
  /// expired at `now_unix_s`; empty otherwise.
  std::optional<UserRow> user_of_token(const std::string& token_hash, double now_unix_s);
  std::vector<TokenRow> tokens_of(std::int64_t user_id);
  bool revoke_token(std::int64_t token_id);
  /// Deletes tokens that expired before `now_unix_s`; returns how many.
  int purge_expired_tokens(double now_unix_s);

 private:
  Database& db_;
};

}  // namespace we::db
