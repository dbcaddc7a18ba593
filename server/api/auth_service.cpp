#include "server/api/auth_service.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <sstream>
#include <stdexcept>

#include "db/database.hpp"
#include "robot/common/checks.hpp"

namespace we::server {

namespace {
// last_used_utc is written at most this often per token: a request is a
// read, not a write.
constexpr double kTouchEvery_s = 60.0;
}  // namespace

std::vector<std::string> AuthParams::validate() const {
  std::vector<std::string> e;
  auto bad = [&](const std::string& what, double v) {
    std::ostringstream m;
    m << what << " (got " << v << ")";
    e.push_back(m.str());
  };
  if (!(session_ttl_h > 0.0 && session_ttl_h <= 24.0 * 30))
    bad("session_ttl_h must be in (0, 720]", session_ttl_h);
  if (!(max_script_token_ttl_days > 0.0))
    bad("max_script_token_ttl_days must be > 0", max_script_token_ttl_days);
  if (!(script_token_ttl_days > 0.0 && script_token_ttl_days <= max_script_token_ttl_days))
    bad("script_token_ttl_days must be in (0, max_script_token_ttl_days]", script_token_ttl_days);
  if (password_min_length < 8)
    bad("password_min_length must be >= 8", static_cast<double>(password_min_length));
  if (password_max_length < password_min_length || password_max_length > 4096)
    bad("password_max_length must be in [password_min_length, 4096]",
        static_cast<double>(password_max_length));
  if (max_queued < 1) bad("max_queued must be >= 1", 0);
  if (hash.ops_limit < 1) bad("hash ops_limit must be >= 1", static_cast<double>(hash.ops_limit));
  if (hash.mem_limit_bytes < 8192)
    bad("hash mem_limit_bytes must be >= 8192", static_cast<double>(hash.mem_limit_bytes));
  for (auto& t : throttle.validate()) e.push_back(t);
  return e;
}

std::string user_name_problem(std::string_view name) {
  if (name.empty() || name.size() > 64) return "a user name has 1 to 64 characters";
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return "a user name is letters, digits, '.', '_' and '-' only";
  }
  return "";
}

std::string password_problem(std::string_view password, const AuthParams& p) {
  if (password.size() < p.password_min_length)
    return "a password needs at least " + std::to_string(p.password_min_length) + " characters";
  if (password.size() > p.password_max_length)
    return "a password has at most " + std::to_string(p.password_max_length) + " characters";
  return "";
}

AuthService::AuthService(std::filesystem::path db_path, AuthParams params, Clock clock)
    : path_(std::move(db_path)),
      params_(common::validated(params, "server.auth")),
      clock_(clock ? std::move(clock) : Clock([] {
        return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
            .count();
      })),
      throttle_(params_.throttle),
      jobs_(params_.max_queued) {
  init_sodium();
  lookup_db_ = std::make_unique<db::Database>(path_);
  job_db_ = std::make_unique<db::Database>(path_);
  job_users_ = std::make_unique<db::UserRepository>(*job_db_);
  refresh_setup(*job_users_);
}

AuthService::~AuthService() { stop(); }

void AuthService::refresh_setup(db::UserRepository& users) {
  const bool none = users.count() == 0;
  std::lock_guard lock(secret_mutex_);
  if (none && setup_secret_.empty()) setup_secret_ = new_setup_secret();
  if (!none) setup_secret_.clear();
  setup_required_ = none;
}

std::string AuthService::setup_secret() const {
  std::lock_guard lock(secret_mutex_);
  return setup_secret_;
}

void AuthService::start() {
  if (started_ || jobs_.closed()) return;
  started_ = true;
  thread_ = std::thread([this] { run(); });
}

void AuthService::stop() {
  jobs_.close();
  if (thread_.joinable()) thread_.join();
  // Jobs never run (not started, or queued after the end) still answer.
  while (auto job = jobs_.pop()) (*job)(nullptr, "the login service has stopped");
}

bool AuthService::submit(Job job) { return jobs_.push(std::move(job)); }

void AuthService::run() {
  // Until closed and drained: what was queued before the stop runs.
  for (;;) {
    jobs_.wait();
    auto job = jobs_.pop();
    if (!job) return;  // closed, nothing left
    Store store{*job_db_, *job_users_, clock_()};
    try {
      (*job)(&store, "");
    } catch (const std::exception& e) {
      // A job answers its request itself; one that throws (a database
      // error) must not end the service.
      spdlog::error("login service job failed: {}", e.what());
    }
  }
}

std::optional<Principal> AuthService::identify(std::string_view token) {
  // Tokens are 43 characters; anything far from that is not one.
  if (token.empty() || token.size() > 256) return std::nullopt;
  const std::string hash = hash_token(token);
  const double now = clock_();
  const auto steady = std::chrono::steady_clock::now();
  {
    std::shared_lock lock(cache_mutex_);
    if (const auto it = cache_.find(hash);
        it != cache_.end() && steady < it->second.until && now < it->second.who.expires_unix_s)
      return it->second.who;
  }
  const std::uint64_t generation = revocations_.load();
  std::lock_guard lock(lookup_mutex_);
  db::UserRepository users(*lookup_db_);
  std::optional<db::TokenOwner> owner;
  try {
    owner = users.find_token(hash, now);
  } catch (const db::DbError& e) {
    spdlog::error("token lookup failed: {}", e.what());
    return std::nullopt;
  }
  if (!owner) return std::nullopt;
  auto& last = touched_[owner->token_id];
  if (now - last >= kTouchEvery_s) {
    try {
      users.touch_token(owner->token_id, now);
      last = now;
    } catch (const db::DbError& e) {
      spdlog::debug("token last-used not written: {}", e.what());
    }
  }
  if (touched_.size() > 4096) touched_.clear();
  Principal who{owner->user.id, std::move(owner->user.name), owner->user.role, owner->token_id,
                owner->kind,    owner->expires_unix_s};
  {
    std::unique_lock cache_lock(cache_mutex_);
    if (cache_.size() > 4096) cache_.clear();
    if (generation == revocations_.load()) cache_[hash] = Cached{who, steady + kCacheFor};
  }
  return who;
}

void AuthService::on_revoked(RevocationFn fn) {
  std::lock_guard lock(listener_mutex_);
  listener_ = std::move(fn);
}

void AuthService::revoked(std::int64_t token_id, std::int64_t user_id) {
  {
    std::unique_lock cache_lock(cache_mutex_);
    ++revocations_;
    std::erase_if(cache_, [&](const auto& entry) {
      const Principal& p = entry.second.who;
      return token_id != 0 ? p.token_id == token_id : p.user_id == user_id;
    });
  }
  std::lock_guard lock(listener_mutex_);
  if (listener_) listener_(token_id, user_id);
}

}  // namespace we::server
