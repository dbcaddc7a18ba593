#pragma once

#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace we::server {

struct LoginThrottleParams {
  /// Attempts a client address may make: a token bucket of `burst` refilled
  /// at `per_minute` [1/min].
  double per_minute = 10.0;
  int burst = 5;
  /// After a failed login of an account, the next attempt at it waits this
  /// long, doubling with every further failure up to `max_delay_s` [s]
  /// (throttle, never lock out: OWASP Authentication Cheat Sheet).
  double first_delay_s = 1.0;
  double max_delay_s = 60.0;
  /// Addresses and accounts remembered; the oldest are forgotten beyond.
  std::size_t max_entries = 4096;
  std::vector<std::string> validate() const;
};

/// Login rate limits per client address and per account name (known or
/// not, so a probe learns nothing). Thread-safe; time is passed in [s].
class LoginThrottle {
 public:
  explicit LoginThrottle(LoginThrottleParams p = {});
  /// Seconds to wait before trying again, or empty when this attempt may go
  /// on (it then uses one of the address's tokens).
  std::optional<double> admit(const std::string& address, const std::string& account, double now_s);
  void failed(const std::string& account, double now_s);
  void succeeded(const std::string& account);

 private:
  struct Bucket {
    double tokens = 0.0;
    double at_s = 0.0;
  };
  struct Failures {
    int count = 0;
    double last_s = 0.0;
  };
  template <class Map>
  void bound(Map& map);

  LoginThrottleParams p_;
  std::mutex mutex_;
  std::map<std::string, Bucket> addresses_;
  std::map<std::string, Failures> accounts_;
};

}  // namespace we::server
