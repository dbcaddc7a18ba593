#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "robot/site/site.hpp"

namespace we::db {
class HistoryReader;
}

namespace we::server {

/// The server's settings (config `server:`), read by the HTTP side and the
/// API's handlers alike.
struct ServerParams {
  std::string address = "0.0.0.0";         ///< listen address (all interfaces: the robot's Wi-Fi)
  int port = 8080;                         ///< TCP port; 0 picks a free one
  std::filesystem::path web_root;          ///< built dashboard; empty = <executable dir>/web
  int io_threads = 2;                      ///< threads running the io_context
  std::uint64_t body_limit_bytes = 65536;  ///< largest request body accepted [bytes]
  /// Events and replies waiting for one WebSocket client before it is
  /// closed as too slow (telemetry is conflated and does not count).
  std::size_t ws_queue_limit = 256;
  /// Kernel send buffer of a WebSocket [bytes] (0: the kernel's own, which
  /// grows to megabytes): small, so a slow phone's backlog stays in the
  /// server's queue, where telemetry is conflated, not in the kernel as
  /// stale frames.
  int ws_send_buffer_bytes = 65536;
  double telemetry_max_rate_hz = 20.0;  ///< WebSocket telemetry rate cap in wall-clock time [Hz]
  double request_timeout_s = 30.0;      ///< HTTP read/write timeout [s]
  /// How long a command's REST reply waits for the robot loop's outcome;
  /// past it the answer is 202 and the outcome follows on the WebSocket [s].
  double command_reply_timeout_s = 0.5;
  /// Open connections (HTTP and WebSocket) beyond which a new one is closed
  /// as soon as it is accepted.
  int max_connections = 128;
  /// Host names the robot answers to, besides any IP address (DNS
  /// rebinding guard: a page whose own name is made to resolve to the robot
  /// sends that name as Host, and is refused).
  std::vector<std::string> host_names = {"localhost", "wetexplorer.local"};
  /// HTTPS and WSS instead of plain HTTP (server.tls; README "TLS"): the
  /// port then speaks only TLS (1.2 or later), with this PEM certificate
  /// chain and its private key, and the login cookie is Secure.
  struct Tls {
    bool enabled = false;
    std::filesystem::path certificate_file;
    std::filesystem::path private_key_file;
  } tls;

  std::vector<std::string> validate() const;
};

class ScheduleService;
class AuthService;

/// Facts the API reports that the robot does not know.
struct AppInfo {
  std::string version;
  std::string site_name;
  site::Site site;
  /// Runs the history routes' reads off the io threads; null: they answer 503.
  db::HistoryReader* history = nullptr;
  /// A mission started without them closes for this long and skips this
  /// much at the start (config sampling.closure_s, sampling.dead_band_s) [s].
  double default_closure_s = 300.0;
  double default_dead_band_s = 20.0;
  /// Answers the stored missions' and schedules' routes; null: they answer 503.
  ScheduleService* schedules = nullptr;
  /// Logins, tokens and users; null: every route but the public ones
  /// (health, the dashboard's files, the e-stop) answers 503.
  AuthService* auth = nullptr;
  /// GET /api/v1/config's: the configuration in effect (file and overrides).
  std::string config_json = "{}";
};

}  // namespace we::server
