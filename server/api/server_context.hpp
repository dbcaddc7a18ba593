#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>

#include "robot/runtime/robot_handle.hpp"
#include "server/api/beast.hpp"
#include "server/api/metrics.hpp"
#include "server/api/server_params.hpp"
#include "server/api/telemetry_hub.hpp"

namespace we::server {

/// A response body made once per version of what it shows (a telemetry seq,
/// a snapshot's pointer) and shared by every request until that changes.
template <typename Key>
class BodyCache {
 public:
  /// The body for `key`, made by `make()` (under the lock: one thread makes it).
  template <typename Make>
  std::shared_ptr<const std::string> get(const Key& key, Make make) {
    std::lock_guard lock(mutex_);
    if (!body_ || !(key_ == key)) {
      body_ = std::make_shared<const std::string>(make());
      key_ = key;
    }
    return body_;
  }

 private:
  std::mutex mutex_;
  Key key_{};
  std::shared_ptr<const std::string> body_;
};

/// What every session and handler shares. Lives as long as the Server.
struct ServerContext {
  ServerContext(const ServerParams& p, runtime::RobotHandle r, AppInfo i)
      : params(p), robot(std::move(r)), info(std::move(i)), web_root(p.web_root) {}

  ServerParams params;
  runtime::RobotHandle robot;
  AppInfo info;
  std::filesystem::path web_root;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  TelemetryHub hub;
  std::atomic<int> connections{0};  ///< sessions alive (ConnectionSlot)
  std::atomic<std::uint64_t> refused_connections{0};
  HttpMetrics http_metrics;  ///< /metrics: requests by route, status, latency
  /// GET /api/v1/status's telemetry part, serialized once per telemetry seq.
  BodyCache<std::uint64_t> status_body;
  /// GET /api/v1/site's body, serialized once per site snapshot.
  BodyCache<std::shared_ptr<const site::Site>> site_body;
  /// GET /api/v1/costmap.png's body, encoded once per costmap.
  BodyCache<std::shared_ptr<const mapping::Costmap>> costmap_png;

  /// Replies that another thread finishes later (a plan preview on the
  /// robot's planning worker). Each waiting completion owns its session;
  /// close() at shutdown drops them while the io_context still runs, and a
  /// worker that finishes after that finds nothing to post to.
  struct Deferred {
    using Completion = std::function<void(Reply)>;
    std::uint64_t add(Completion c) {
      std::lock_guard lock(mutex);
      if (closed) return 0;
      waiting.emplace(next, std::move(c));
      return next++;
    }
    void complete(std::uint64_t id, Reply res) {
      // Held while the completion posts to its session, so close() cannot
      // stop the io_context in between.
      std::lock_guard lock(mutex);
      const auto it = waiting.find(id);
      if (closed || it == waiting.end()) return;
      const Completion c = std::move(it->second);
      waiting.erase(it);
      c(std::move(res));
    }
    void close() {
      std::map<std::uint64_t, Completion> dropped;
      {
        std::lock_guard lock(mutex);
        closed = true;
        dropped.swap(waiting);
      }
    }
    std::mutex mutex;
    bool closed = false;
    std::uint64_t next = 1;
    std::map<std::uint64_t, Completion> waiting;
  };
  std::shared_ptr<Deferred> deferred = std::make_shared<Deferred>();

  /// Records who did what as a robot event (stored and broadcast in order
  /// with the robot's own; issue "API v1": every control action is an event
  /// with its user).
  void audit(runtime::EventLevel level, const std::string& kind, const std::string& message) {
    robot.post(runtime::Note{level, kind, message.substr(0, 1024)});
  }
};

/// One open connection, counted in ServerContext::connections for as long
/// as the session holding it lives.
class ConnectionSlot {
 public:
  explicit ConnectionSlot(ServerContext& ctx) : ctx_(ctx) { ++ctx_.connections; }
  ~ConnectionSlot() { --ctx_.connections; }
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;

 private:
  ServerContext& ctx_;
};

}  // namespace we::server
