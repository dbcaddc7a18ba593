#include "server/api/login_throttle.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace we::server {

std::vector<std::string> LoginThrottleParams::validate() const {
  std::vector<std::string> e;
  auto bad = [&](const char* what, double v) {
    std::ostringstream m;
    m << what << " (got " << v << ")";
    e.push_back(m.str());
  };
  if (!(per_minute > 0.0)) bad("login_per_minute must be > 0", per_minute);
  if (burst < 1) bad("login_burst must be >= 1", burst);
  if (!(first_delay_s >= 0.0)) bad("login_failure_delay_s must be >= 0", first_delay_s);
  if (!(max_delay_s >= first_delay_s))
    bad("login_failure_max_delay_s must be >= the first delay", max_delay_s);
  if (max_entries < 1) bad("the throttle must remember at least one entry", 0);
  return e;
}

LoginThrottle::LoginThrottle(LoginThrottleParams p) : p_(p) {}

template <class Map>
void LoginThrottle::bound(Map& map) {
  // Forget the entry touched longest ago (a flood of made-up names or
  // addresses cannot grow memory without bound).
  while (map.size() > p_.max_entries) {
    auto oldest = std::min_element(map.begin(), map.end(), [](const auto& a, const auto& b) {
      if constexpr (requires { a.second.at_s; })
        return a.second.at_s < b.second.at_s;
      else
        return a.second.last_s < b.second.last_s;
    });
    map.erase(oldest);
  }
}

std::optional<double> LoginThrottle::admit(const std::string& address, const std::string& account,
                                           double now_s) {
  std::lock_guard lock(mutex_);
  if (const auto it = accounts_.find(account); it != accounts_.end() && it->second.count > 0) {
    const double delay =
        std::min(p_.max_delay_s, p_.first_delay_s * std::pow(2.0, it->second.count - 1));
    const double wait = it->second.last_s + delay - now_s;
    if (wait > 0.0) return wait;
  }
  auto [it, fresh] = addresses_.try_emplace(address, Bucket{static_cast<double>(p_.burst), now_s});
  Bucket& b = it->second;
  b.tokens = std::min<double>(p_.burst, b.tokens + (now_s - b.at_s) * p_.per_minute / 60.0);
  b.at_s = now_s;
  if (b.tokens < 1.0) return (1.0 - b.tokens) * 60.0 / p_.per_minute;
  b.tokens -= 1.0;
  if (fresh) bound(addresses_);
  return std::nullopt;
}

void LoginThrottle::failed(const std::string& account, double now_s) {
  std::lock_guard lock(mutex_);
  auto& f = accounts_[account];
  f.count = std::min(f.count + 1, 64);
  f.last_s = now_s;
  bound(accounts_);
}

void LoginThrottle::succeeded(const std::string& account) {
  std::lock_guard lock(mutex_);
  accounts_.erase(account);
}

}  // namespace we::server
