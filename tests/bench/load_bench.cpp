// The server under load, run by hand (not in ctest): while the twin drives
// the demo route in real time, wrk hammers GET /api/v1/status and, in the
// same run, nginx serves the same bytes as a static file to the same wrk
// command; 50 WebSocket clients take the 20 Hz telemetry (delivery latency
// from the frame's server_time_unix_ms); the robot loop's start lateness is
// compared with and without the load; the e-stop's latency is measured from
// the request to the robot applying it (motors zero), under the load, and
// again on the 100 m wetland while a plan runs on the planning worker.
//
//   build/bench/load_bench [--duration S] [--clients N] [--connections C] [--json]
//
// Needs wrk and nginx-light (apt-get install wrk nginx-light).
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "robot/common/stats.hpp"
#include "server/app.hpp"
#include "server/app_config.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/wetland_site.hpp"

extern char** environ;

namespace {

using namespace we::test::http_client;
using nlohmann::json;
namespace fs = std::filesystem;

double unix_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Requests/sec from wrk's summary, or -1 when it did not run.
double run_wrk(const std::string& url, const std::string& header, int connections,
               double duration_s, std::string* raw) {
  std::string cmd = "wrk -t2 -c" + std::to_string(connections) + " -d" +
                    std::to_string(static_cast<int>(duration_s)) + "s --latency ";
  if (!header.empty()) cmd += "-H '" + header + "' ";
  cmd += url + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1.0;
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof(buf), p)) out += buf;
  pclose(p);
  if (raw) *raw = out;
  const auto at = out.find("Requests/sec:");
  if (at == std::string::npos) return -1.0;
  return std::stod(out.substr(at + 13));
}

// The p-quantile of a lateness histogram's delta (bucket upper bounds).
double histogram_quantile(const std::vector<std::uint64_t>& counts, double q) {
  std::uint64_t total = 0;
  for (auto c : counts) total += c;
  if (total == 0) return 0.0;
  const auto& bounds = we::time::TaskStats::kLateBounds;
  std::uint64_t acc = 0;
  for (std::size_t b = 0; b < counts.size(); ++b) {
    acc += counts[b];
    if (static_cast<double>(acc) >= q * static_cast<double>(total))
      return b < bounds.size() ? bounds[b] : 1.0;
  }
  return 1.0;
}

// Lateness histogram of every robot loop task, summed.
std::vector<std::uint64_t> lateness(const we::runtime::RobotHandle& robot) {
  std::vector<std::uint64_t> sum(we::time::TaskStats::kLateBounds.size() + 1, 0);
  for (const auto& s : robot.loop_stats())
    for (std::size_t b = 0; b < sum.size(); ++b) sum[b] += s.late_histogram[b];
  return sum;
}

std::vector<std::uint64_t> minus(std::vector<std::uint64_t> a,
                                 const std::vector<std::uint64_t>& b) {
  for (std::size_t i = 0; i < a.size(); ++i) a[i] -= b[i];
  return a;
}

// N WebSocket clients on one io_context thread, each recording the
// delivery latency of every telemetry frame [ms].
class WsSwarm {
 public:
  WsSwarm(std::uint16_t port, const std::string& token, int n) {
    for (int i = 0; i < n; ++i) {
      auto c = std::make_shared<Client>(ioc_);
      beast::get_lowest_layer(c->ws).connect(
          tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
      c->ws.set_option(websocket::stream_base::decorator([token](websocket::request_type& req) {
        req.set(http::field::authorization, "Bearer " + token);
      }));
      c->ws.handshake("127.0.0.1:" + std::to_string(port), "/api/v1/ws");
      clients_.push_back(c);
    }
  }
  void start() {
    for (auto& c : clients_) read(c);
    thread_ = std::thread([this] { ioc_.run(); });
  }
  void recording(bool on) { recording_ = on; }
  std::vector<double> stop() {
    for (auto& c : clients_) {
      net::post(ioc_, [c] {
        beast::error_code ec;
        beast::get_lowest_layer(c->ws).socket().close(ec);
      });
    }
    thread_.join();
    std::lock_guard lock(mutex_);
    return latencies_;
  }

 private:
  struct Client {
    explicit Client(net::io_context& ioc) : ws(ioc) {}
    websocket::stream<beast::tcp_stream> ws;
    beast::flat_buffer buf;
  };
  void read(const std::shared_ptr<Client>& c) {
    c->ws.async_read(c->buf, [this, c](beast::error_code ec, std::size_t) {
      if (ec) return;
      const double now = unix_ms();
      const auto m = json::parse(beast::buffers_to_string(c->buf.data()), nullptr, false);
      c->buf.consume(c->buf.size());
      if (recording_ && m.is_object() && m.value("type", "") == "telemetry" &&
          m.contains("server_time_unix_ms")) {
        std::lock_guard lock(mutex_);
        latencies_.push_back(now - m["server_time_unix_ms"].get<double>());
      }
      read(c);
    });
  }
  net::io_context ioc_;
  std::vector<std::shared_ptr<Client>> clients_;
  std::thread thread_;
  std::atomic<bool> recording_{false};
  std::mutex mutex_;
  std::vector<double> latencies_;
};

pid_t spawn(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return -1;
  return pid;
}

// `n` e-stops over HTTP from anyone, each from the request to the loop
// applying it (its "mode estop" event) [ms], released and driving again
// between them; sorted.
std::vector<double> measure_estops(const we::runtime::RobotHandle& robot, std::uint16_t port,
                                   const std::string& op, int n) {
  std::vector<double> estop_ms;
  std::mutex estop_mutex;
  double estop_sent = 0.0;
  const auto sub = robot.subscribe_events([&](const we::runtime::Event& e) {
    if (e.kind == "mode" && e.message.starts_with("mode estop")) {
      std::lock_guard lock(estop_mutex);
      estop_ms.push_back(unix_ms() - estop_sent);
    }
  });
  for (int i = 0; i < n; ++i) {
    {
      std::lock_guard lock(estop_mutex);
      estop_sent = unix_ms();
    }
    request_as("-", port, http::verb::post, "/api/v1/robot/estop");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    request_as(op, port, http::verb::post, "/api/v1/robot/estop/release");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    request_as(op, port, http::verb::post, "/api/v1/robot/demo", R"({"enabled": true})");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  robot.unsubscribe(sub);
  std::lock_guard lock(estop_mutex);
  std::sort(estop_ms.begin(), estop_ms.end());
  return estop_ms;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"WetExplorer server load benchmark (wrk, nginx, WebSocket clients, e-stop)"};
  double duration_s = 10.0;
  int clients = 50;
  int connections = 50;
  bool as_json = false;
  int realtime_priority = 0;
  cli.add_option("--duration", duration_s, "Seconds of each wrk run");
  cli.add_option("--clients", clients, "WebSocket clients");
  cli.add_option("--connections", connections, "wrk connections (-c)");
  cli.add_flag("--json", as_json, "Print one JSON object");
  cli.add_option("--realtime-priority", realtime_priority,
                 "robot.loop.executor.realtime_priority (SCHED_FIFO; 0 = off)");
  CLI11_PARSE(cli, argc, argv);
  if (std::system("command -v wrk >/dev/null && command -v nginx >/dev/null") != 0) {
    std::cerr << "load_bench: needs wrk and nginx (apt-get install wrk nginx-light)\n";
    return 2;
  }
  const char* src = std::getenv("WETEXPLORER_SOURCE_DIR");
  const fs::path root = src ? src : ".";
  const fs::path tmp = fs::temp_directory_path() / ("we-load-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const fs::path db = tmp / "load.db";
  const std::string viewer = grant(db, "vic", we::db::Role::kViewer);
  const std::string op = grant(db, "olga", we::db::Role::kOperator);

  // Real time (paced at 1x): the loop's lateness is what a robot would see.
  auto cfg = we::server::load_app_config(
      root / "config/wetexplorer.yaml",
      {"server.address=127.0.0.1", "server.port=0", "database.path=" + db.string(),
       "logging.level=error", "robot.loop.executor.sim_speed=1",
       "robot.loop.executor.realtime_priority=" + std::to_string(realtime_priority)});
  spdlog::set_level(spdlog::level::err);
  we::server::App app(cfg, root / "build");
  const auto port = app.start();
  const auto robot = app.robot();
  std::this_thread::sleep_for(std::chrono::seconds(2));

  // 1. The loop without load.
  const auto idle0 = lateness(robot);
  std::this_thread::sleep_for(std::chrono::duration<double>(duration_s));
  const auto idle = minus(lateness(robot), idle0);

  // 2. Under load: WebSocket clients, wrk on status, then e-stops.
  WsSwarm swarm(port, viewer, clients);
  swarm.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  swarm.recording(true);
  const auto load0 = lateness(robot);
  std::string wrk_status_raw;
  double status_rps = 0.0;
  std::thread wrk([&] {
    status_rps =
        run_wrk("http://127.0.0.1:" + std::to_string(port) + "/api/v1/status",
                "Authorization: Bearer " + viewer, connections, duration_s, &wrk_status_raw);
  });
  // E-stops in the second half of the wrk run: request -> the loop applying it.
  std::this_thread::sleep_for(std::chrono::duration<double>(duration_s / 2));
  auto estop_ms = measure_estops(robot, port, op, 5);
  wrk.join();
  const auto loaded = minus(lateness(robot), load0);
  auto latencies = swarm.stop();

  // 3. nginx on the same bytes, the same wrk command.
  const std::string body = request_as(viewer, port, http::verb::get, "/api/v1/status").body;
  app.stop();
  fs::create_directories(tmp / "www");
  std::ofstream(tmp / "www" / "status.json") << body;
  const int nginx_port = 20000 + static_cast<int>(::getpid() % 20000);
  std::ofstream(tmp / "nginx.conf")
      << "daemon off; worker_processes 2; pid " << (tmp / "nginx.pid").string() << "; error_log "
      << (tmp / "error.log").string()
      << ";\nevents { worker_connections 1024; }\nhttp { access_log off; "
         "client_body_temp_path "
      << (tmp / "body").string() << "; server { listen 127.0.0.1:" << nginx_port
      << "; location / { root " << (tmp / "www").string() << "; } } }\n";
  const pid_t nginx = spawn({"nginx", "-p", tmp.string(), "-c", (tmp / "nginx.conf").string()});
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::string wrk_nginx_raw;
  const double nginx_rps =
      run_wrk("http://127.0.0.1:" + std::to_string(nginx_port) + "/status.json", "", connections,
              duration_s, &wrk_nginx_raw);
  if (nginx > 0) {
    kill(nginx, SIGQUIT);
    waitpid(nginx, nullptr, 0);
  }
  // 4. The e-stop on the 100 m wetland while a plan preview runs on the
  // robot's planning worker all the time, under the same load. The search
  // is made to use its whole time limit (no relaxed search, no analytic
  // shot), as in ServerOnTheWetland.APlanOnTheLargeMapDoesNotDelayTheEStop.
  std::vector<double> plan_estop_ms;
  int plans = 0;
  {
    const fs::path wdb = tmp / "wetland.db";
    const std::string wop = grant(wdb, "olga", we::db::Role::kOperator);
    const std::string wviewer = grant(wdb, "vic", we::db::Role::kViewer);
    auto wcfg = we::server::load_app_config(
        root / "config/wetexplorer.yaml",
        {"server.address=127.0.0.1", "server.port=0", "database.path=" + wdb.string(),
         "site_file=" + we::test::write_wetland_site(tmp).string(), "logging.level=error",
         "robot.loop.executor.sim_speed=1", "robot.perception.enabled=false",
         "robot.loop.executor.realtime_priority=" + std::to_string(realtime_priority),
         "planning.hybrid_astar.relax_after_iterations=0",
         "planning.hybrid_astar.analytic_expansion_max_length_m=0.01",
         "planning.hybrid_astar.max_planning_time_s=1.5"});
    we::server::App wetland(wcfg, root / "build");
    const auto wport = wetland.start();
    std::this_thread::sleep_for(std::chrono::seconds(1));
    std::atomic<bool> planning{true};
    std::thread planner([&] {
      while (planning) {
        const auto r = request_as(wop, wport, http::verb::post, "/api/v1/plan",
                                  R"({"goal": {"x_m": 93.47, "y_m": 49.20, "yaw_rad": -1.88}})");
        if (r.status != 503u) ++plans;
      }
    });
    WsSwarm wswarm(wport, wviewer, clients);
    wswarm.start();
    std::thread wwrk([&] {
      run_wrk("http://127.0.0.1:" + std::to_string(wport) + "/api/v1/status",
              "Authorization: Bearer " + wviewer, connections, duration_s, nullptr);
    });
    std::this_thread::sleep_for(std::chrono::duration<double>(duration_s / 2));
    plan_estop_ms = measure_estops(wetland.robot(), wport, wop, 5);
    wwrk.join();
    planning = false;
    planner.join();
    wswarm.stop();
    wetland.stop();
  }
  fs::remove_all(tmp);

  std::sort(latencies.begin(), latencies.end());
  const double p50 = we::common::quantile(latencies, 0.5);
  const double p99 = we::common::quantile(latencies, 0.99);
  const double idle_p99_ms = histogram_quantile(idle, 0.99) * 1e3;
  const double load_p99_ms = histogram_quantile(loaded, 0.99) * 1e3;
  const double estop_med = estop_ms.empty() ? -1 : we::common::quantile(estop_ms, 0.5);
  const double estop_max = estop_ms.empty() ? -1 : estop_ms.back();
  const json out{{"realtime_priority", realtime_priority},
                 {"status_rps", status_rps},
                 {"nginx_rps", nginx_rps},
                 {"status_over_nginx", nginx_rps > 0 ? status_rps / nginx_rps : 0.0},
                 {"status_bytes", body.size()},
                 {"ws_clients", clients},
                 {"ws_frames", latencies.size()},
                 {"ws_latency_p50_ms", p50},
                 {"ws_latency_p99_ms", p99},
                 {"loop_late_p99_idle_ms", idle_p99_ms},
                 {"loop_late_p99_load_ms", load_p99_ms},
                 {"estops", estop_ms.size()},
                 {"estop_median_ms", estop_med},
                 {"estop_max_ms", estop_max},
                 {"plans_during_estops", plans},
                 {"estop_planning_median_ms",
                  plan_estop_ms.empty() ? -1 : we::common::quantile(plan_estop_ms, 0.5)},
                 {"estop_planning_max_ms", plan_estop_ms.empty() ? -1 : plan_estop_ms.back()}};
  if (as_json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf(
      "server load benchmark: wrk -t2 -c%d -d%ds, %d WebSocket clients, twin at 1x, loop "
      "priority %s\n\n",
      connections, static_cast<int>(duration_s), clients,
      realtime_priority > 0 ? ("SCHED_FIFO " + std::to_string(realtime_priority)).c_str()
                            : "normal");
  std::printf("%-44s %12s %14s\n", "measure", "value", "target");
  std::printf("%-44s %12.0f %14s\n", "GET /api/v1/status [req/s]", status_rps, "");
  std::printf("%-44s %12.0f %14s\n", "nginx, same bytes [req/s]", nginx_rps, "");
  std::printf("%-44s %12.2f %14s\n", "status / nginx", out["status_over_nginx"].get<double>(),
              ">= 0.5");
  std::printf("%-44s %12zu %14s\n", "telemetry frames received", latencies.size(), "");
  std::printf("%-44s %12.2f %14s\n", "telemetry delivery p50 [ms]", p50, "");
  std::printf("%-44s %12.2f %14s\n", "telemetry delivery p99 [ms]", p99, "<= 50");
  std::printf("%-44s %12.2f %14s\n", "loop start lateness p99, idle [ms]", idle_p99_ms, "");
  std::printf("%-44s %12.2f %14s\n", "loop start lateness p99, load [ms]", load_p99_ms, "+ <= 1");
  std::printf("%-44s %12.1f %14s\n", "e-stop request -> applied, median [ms]", estop_med, "");
  std::printf("%-44s %12.1f %14s\n", "e-stop request -> applied, max [ms]", estop_max, "<= 100");
  std::printf("%-44s %12.1f %14s\n", "e-stop, 100 m map planning, median [ms]",
              out["estop_planning_median_ms"].get<double>(), "");
  std::printf("%-44s %12.1f %14s\n", "e-stop, 100 m map planning, max [ms]",
              out["estop_planning_max_ms"].get<double>(), "<= 100");
  std::printf("%-44s %12d %14s\n", "plans answered meanwhile (1.5 s each)", plans, "");
  std::printf("\n(lateness: histogram bucket bounds, 0.1 ms to 100 ms; status body %zu bytes)\n",
              body.size());
  return 0;
}
