#include "server/api/metrics.hpp"

#include <chrono>
#include <cstdio>

#include "db/record_writer.hpp"
#include "server/api/server_context.hpp"

namespace we::server {

namespace {

void append(std::string& out, const char* fmt, auto... args) {
  char line[512];
  const int n = std::snprintf(line, sizeof(line), fmt, args...);
  if (n > 0) out.append(line, static_cast<std::size_t>(std::min<int>(n, sizeof(line) - 1)));
}

void header(std::string& out, const char* name, const char* type, const char* help) {
  append(out, "# HELP %s %s\n# TYPE %s %s\n", name, help, name, type);
}

// Label values escape backslash, quote and newline (exposition format 0.0.4).
std::string escaped(std::string_view v) {
  std::string out;
  for (const char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

const char* record_kind(std::size_t i) { return db::to_string(static_cast<db::RecordKind>(i)); }

}  // namespace

void HttpMetrics::record(const std::string& route, unsigned status, double seconds) {
  std::lock_guard lock(mutex_);
  ++requests_[{route, status}];
  auto& l = latency_[route];
  for (std::size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) {
      ++l.buckets[i];
      break;
    }
  }
  ++l.count;
  l.sum_s += seconds;
}

void HttpMetrics::render(std::string& out) const {
  std::lock_guard lock(mutex_);
  header(out, "wetexplorer_http_requests_total", "counter",
         "HTTP requests answered, by route template and status.");
  for (const auto& [key, n] : requests_)
    append(out, "wetexplorer_http_requests_total{route=\"%s\",code=\"%u\"} %llu\n",
           escaped(key.first).c_str(), key.second, static_cast<unsigned long long>(n));
  header(out, "wetexplorer_http_request_duration_seconds", "histogram",
         "Time from a request read to its answer queued, by route template.");
  for (const auto& [route, l] : latency_) {
    const std::string r = escaped(route);
    std::uint64_t cumulative = 0;
    for (std::size_t i = 0; i < kBuckets.size(); ++i) {
      cumulative += l.buckets[i];
      append(out, "wetexplorer_http_request_duration_seconds_bucket{route=\"%s\",le=\"%g\"} %llu\n",
             r.c_str(), kBuckets[i], static_cast<unsigned long long>(cumulative));
    }
    append(out, "wetexplorer_http_request_duration_seconds_bucket{route=\"%s\",le=\"+Inf\"} %llu\n",
           r.c_str(), static_cast<unsigned long long>(l.count));
    append(out, "wetexplorer_http_request_duration_seconds_sum{route=\"%s\"} %.9g\n", r.c_str(),
           l.sum_s);
    append(out, "wetexplorer_http_request_duration_seconds_count{route=\"%s\"} %llu\n", r.c_str(),
           static_cast<unsigned long long>(l.count));
  }
}

std::string render_metrics(ServerContext& ctx) {
  std::string out;
  out.reserve(16 * 1024);
  ctx.http_metrics.render(out);

  header(out, "wetexplorer_websocket_clients", "gauge", "WebSocket clients connected.");
  append(out, "wetexplorer_websocket_clients %zu\n", ctx.hub.size());
  header(out, "wetexplorer_websocket_telemetry_superseded_total", "counter",
         "Telemetry frames replaced by a newer one before a slow client took them.");
  append(out, "wetexplorer_websocket_telemetry_superseded_total %llu\n",
         static_cast<unsigned long long>(ctx.hub.dropped()));
  header(out, "wetexplorer_connections", "gauge", "Open HTTP and WebSocket connections.");
  append(out, "wetexplorer_connections %d\n", ctx.connections.load());
  header(out, "wetexplorer_connections_refused_total", "counter",
         "Connections closed at accept: server.max_connections reached.");
  append(out, "wetexplorer_connections_refused_total %llu\n",
         static_cast<unsigned long long>(ctx.refused_connections.load()));
  header(out, "wetexplorer_uptime_seconds", "gauge", "Seconds since the server started.");
  append(out, "wetexplorer_uptime_seconds %.3f\n",
         std::chrono::duration<double>(std::chrono::steady_clock::now() - ctx.started).count());

  const runtime::Telemetry t = ctx.robot.telemetry();
  header(out, "wetexplorer_robot_sim_time_seconds", "gauge", "The robot loop's clock.");
  append(out, "wetexplorer_robot_sim_time_seconds %.3f\n", t.sim_time_s);
  header(out, "wetexplorer_robot_mode", "gauge", "1 for the robot's current mode.");
  append(out, "wetexplorer_robot_mode{mode=\"%s\"} 1\n", runtime::to_string(t.mode));
  header(out, "wetexplorer_storage_ok", "gauge", "1 while the database can be written.");
  append(out, "wetexplorer_storage_ok %d\n", t.storage.ok ? 1 : 0);
  header(out, "wetexplorer_storage_queued_records", "gauge",
         "Records waiting in memory for their commit.");
  append(out, "wetexplorer_storage_queued_records %zu\n", t.storage.queued);
  header(out, "wetexplorer_storage_rows_per_second", "gauge", "Commit rate over about a second.");
  append(out, "wetexplorer_storage_rows_per_second %.3f\n", t.storage.rows_per_s);
  header(out, "wetexplorer_storage_last_commit_seconds", "gauge", "The last commit's duration.");
  append(out, "wetexplorer_storage_last_commit_seconds %.6f\n", t.storage.last_commit_ms / 1e3);
  header(out, "wetexplorer_storage_max_commit_seconds", "gauge", "The longest commit.");
  append(out, "wetexplorer_storage_max_commit_seconds %.6f\n", t.storage.max_commit_ms / 1e3);
  header(out, "wetexplorer_storage_refused_records_total", "counter",
         "Records refused at offer (queue full, thinned, paused), by kind.");
  for (std::size_t i = 0; i < t.storage.refused.size(); ++i)
    append(out, "wetexplorer_storage_refused_records_total{kind=\"%s\"} %llu\n", record_kind(i),
           static_cast<unsigned long long>(t.storage.refused[i]));
  header(out, "wetexplorer_storage_failed_records_total", "counter",
         "Records accepted, then rejected by the database or given up, by kind.");
  for (std::size_t i = 0; i < t.storage.failed.size(); ++i)
    append(out, "wetexplorer_storage_failed_records_total{kind=\"%s\"} %llu\n", record_kind(i),
           static_cast<unsigned long long>(t.storage.failed[i]));

  const auto tasks = ctx.robot.loop_stats();
  // One series per robot loop task.
  auto per_task = [&](const char* name, const char* type, const char* help, auto value) {
    header(out, name, type, help);
    for (const auto& s : tasks)
      append(out, "%s{task=\"%s\"} %.15g\n", name, escaped(s.name).c_str(),
             static_cast<double>(value(s)));
  };
  per_task("wetexplorer_loop_task_runs_total", "counter", "Ticks a robot loop task ran.",
           [](const auto& s) { return s.runs; });
  per_task("wetexplorer_loop_task_overruns_total", "counter",
           "Ticks a robot loop task skipped because the loop reached them late.",
           [](const auto& s) { return s.overruns; });
  per_task("wetexplorer_loop_task_period_seconds", "gauge", "A robot loop task's period.",
           [](const auto& s) { return s.rate_hz > 0 ? 1.0 / s.rate_hz : 0.0; });
  per_task("wetexplorer_loop_task_run_seconds_total", "counter",
           "Wall-clock time spent running a robot loop task.",
           [](const auto& s) { return s.total_run_wall_s; });
  per_task("wetexplorer_loop_task_max_run_seconds", "gauge",
           "The longest single run of a robot loop task.",
           [](const auto& s) { return s.max_run_wall_s; });
  per_task("wetexplorer_loop_task_max_late_seconds", "gauge",
           "The latest a robot loop task's run started after its deadline (wall clock).",
           [](const auto& s) { return s.max_late_wall_s; });
  return out;
}

}  // namespace we::server
