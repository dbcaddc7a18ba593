#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>

namespace we::server {

struct ServerContext;

/// Requests by route and status and their latency, for /metrics. Routes are
/// templates (routes.hpp; "static" for the dashboard's files, "unmatched" for
/// no route), so the label set is bounded. Thread-safe.
class HttpMetrics {
 public:
  /// Histogram bucket upper bounds [s].
  static constexpr std::array<double, 12> kBuckets = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
                                                      0.05,   0.1,   0.25,   0.5,   1.0,  5.0};
  void record(const std::string& route, unsigned status, double seconds);
  /// Prometheus text (format 0.0.4) of the request counters and latencies.
  void render(std::string& out) const;

 private:
  struct Latency {
    std::array<std::uint64_t, kBuckets.size()> buckets{};  ///< not cumulative
    std::uint64_t count = 0;
    double sum_s = 0.0;
  };
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, unsigned>, std::uint64_t> requests_;
  std::map<std::string, Latency> latency_;
};

/// GET /metrics: HTTP, WebSocket, connection, storage writer and robot loop
/// figures as Prometheus text.
std::string render_metrics(ServerContext& ctx);

}  // namespace we::server
