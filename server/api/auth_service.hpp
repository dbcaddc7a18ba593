#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

#include "db/user_repository.hpp"
#include "server/api/credentials.hpp"
#include "server/api/job_queue.hpp"
#include "server/api/login_throttle.hpp"

namespace we::db {
class Database;
}

namespace we::server {

struct AuthParams {
  double session_ttl_h = 12.0;  ///< a browser's login lasts this long, a field day [h]
  /// A script token's life when none is asked for, and the longest one [days].
  double script_token_ttl_days = 90.0;
  double max_script_token_ttl_days = 3650.0;
  /// False: anyone who can reach the server may e-stop the robot (a person
  /// in the field who sees danger); true: a login (any role) is needed.
  bool estop_requires_login = false;
  std::size_t password_min_length = 8;     ///< characters (NIST SP 800-63B) [bytes]
  std::size_t password_max_length = 1024;  ///< bounds the work a login can ask for [bytes]
  std::size_t max_queued = 16;             ///< jobs waiting (the routes answer 503 beyond)
  PasswordHashParams hash;
  LoginThrottleParams throttle;
  std::vector<std::string> validate() const;
};

/// Why `name` cannot be a user's name ("" when it can): 1 to 64 letters,
/// digits, '.', '_' or '-'.
std::string user_name_problem(std::string_view name);
/// Why `password` is refused ("" when it is not): its length against
/// `p`'s bounds. Nothing else is required of it (NIST SP 800-63B 5.1.1).
std::string password_problem(std::string_view password, const AuthParams& p);

/// Who sent a request: a user, by one of their live tokens.
struct Principal {
  std::int64_t user_id = 0;
  std::string user;
  db::Role role = db::Role::kViewer;
  std::int64_t token_id = 0;
  db::TokenKind kind = db::TokenKind::kScript;
  double expires_unix_s = 0.0;  ///< UTC [s since 1970]
};

/// Logins, tokens and users (issue "API v1", logins and roles). Two SQLite
/// connections: a lookup one under a mutex, for the one keyed read that
/// names the sender of every request (any io thread), and the service
/// thread's own, for jobs: Argon2id hashing (about 150 ms and 64 MiB each,
/// never on an io thread, one at a time) and every change to users and
/// tokens. Only hashes are stored.
class AuthService {
 public:
  using Clock = std::function<double()>;  ///< Unix time [s]
  /// A job's view of the store (on the service thread).
  struct Store {
    db::Database& db;
    db::UserRepository& users;
    double now_unix_s;
  };
  using Job = std::function<void(Store* store, const std::string& error)>;
  /// Called (on the service thread) after tokens were revoked: `token_id`,
  /// or every token of `user_id` when token_id is 0.
  using RevocationFn = std::function<void(std::int64_t token_id, std::int64_t user_id)>;

  /// Opens `db_path` (migrated by the caller). Throws std::invalid_argument
  /// for bad params, db::DbError when the file cannot be opened.
  AuthService(std::filesystem::path db_path, AuthParams params, Clock clock = {});
  ~AuthService();
  AuthService(const AuthService&) = delete;
  AuthService& operator=(const AuthService&) = delete;

  void start();
  /// Runs the jobs already queued, then joins. Idempotent.
  void stop();
  /// False when the queue is full or the service stopped.
  bool submit(Job job);

  /// The live token's owner, or empty (unknown, expired, revoked, or its
  /// user removed). Any thread. An answer is remembered for kCacheFor, so
  /// a busy client costs one database read a second; a revocation through
  /// this service forgets it at once, one by another process (`wetexplorer
  /// token revoke`) counts within kCacheFor.
  std::optional<Principal> identify(std::string_view token);
  static constexpr std::chrono::milliseconds kCacheFor{1000};
  /// Jobs call this after revoking tokens; the listener closes their sockets.
  void revoked(std::int64_t token_id, std::int64_t user_id);
  void on_revoked(RevocationFn fn);

  /// No user exists: the first-start setup is open, with this one-time
  /// secret ("" once a user exists). Made at construction.
  bool setup_required() const { return setup_required_.load(); }
  std::string setup_secret() const;
  /// On the service thread, after a job added or removed users.
  void refresh_setup(db::UserRepository& users);

  const AuthParams& params() const { return params_; }
  LoginThrottle& throttle() { return throttle_; }
  double now() const { return clock_(); }

 private:
  void run();

  std::filesystem::path path_;
  AuthParams params_;
  Clock clock_;
  LoginThrottle throttle_;

  std::mutex lookup_mutex_;
  std::unique_ptr<db::Database> lookup_db_;
  struct Cached {
    Principal who;
    std::chrono::steady_clock::time_point until;
  };
  std::shared_mutex cache_mutex_;
  std::unordered_map<std::string, Cached> cache_;  ///< token hash -> its owner, for a while
  /// Counts revocations: a lookup that raced one is not cached.
  std::atomic<std::uint64_t> revocations_{0};
  std::map<std::int64_t, double> touched_;  ///< token id -> last_used written [unix s]

  std::unique_ptr<db::Database> job_db_;
  std::unique_ptr<db::UserRepository> job_users_;
  std::atomic<bool> setup_required_{false};
  mutable std::mutex secret_mutex_;
  std::string setup_secret_;

  std::mutex listener_mutex_;
  RevocationFn listener_;

  JobQueue<Job> jobs_;
  bool started_ = false;
  std::thread thread_;
};

}  // namespace we::server
