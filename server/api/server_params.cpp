#include "server/api/server_params.hpp"

#include <sstream>

#include "server/api/beast.hpp"

namespace we::server {

std::vector<std::string> ServerParams::validate() const {
  std::vector<std::string> errors;
  auto bad = [&](const std::string& field, const std::string& msg) {
    errors.push_back(field + ": " + msg);
  };
  beast::error_code ec;
  net::ip::make_address(address, ec);
  if (ec) bad("address", "not an IP address (got '" + address + "')");
  if (port < 0 || port > 65535)
    bad("port", "must be within [0, 65535] (got " + std::to_string(port) + ")");
  if (io_threads < 1 || io_threads > 16)
    bad("io_threads", "must be within [1, 16] (got " + std::to_string(io_threads) + ")");
  if (body_limit_bytes < 1024 || body_limit_bytes > (1ull << 30)) {
    bad("body_limit_bytes",
        "must be within [1024, 2^30] (got " + std::to_string(body_limit_bytes) + ")");
  }
  if (ws_queue_limit < 32 || ws_queue_limit > 65536) {
    bad("ws_queue_limit",
        "must be within [32, 65536] (got " + std::to_string(ws_queue_limit) + ")");
  }
  if (!(command_reply_timeout_s >= 0.0 && command_reply_timeout_s <= 10.0))
    bad("command_reply_timeout_s",
        "must be within [0, 10] s (got " + std::to_string(command_reply_timeout_s) + ")");
  if (ws_send_buffer_bytes != 0 &&
      (ws_send_buffer_bytes < 2048 || ws_send_buffer_bytes > (64 << 20))) {
    bad("ws_send_buffer_bytes", "must be 0 (the kernel's) or within [2048, 64 MiB] (got " +
                                    std::to_string(ws_send_buffer_bytes) + ")");
  }
  if (!(telemetry_max_rate_hz > 0.0 && telemetry_max_rate_hz <= 100.0)) {
    std::ostringstream m;
    m << "must be within (0, 100] Hz (got " << telemetry_max_rate_hz << ")";
    bad("telemetry_max_rate_hz", m.str());
  }
  if (max_connections < 1 || max_connections > 10000) {
    bad("max_connections",
        "must be within [1, 10000] (got " + std::to_string(max_connections) + ")");
  }
  for (const auto& h : host_names) {
    if (h.empty() || h.find_first_of(" :/") != std::string::npos)
      bad("host_names", "entries must be bare host names (got '" + h + "')");
  }
  if (tls.enabled && (tls.certificate_file.empty() || tls.private_key_file.empty()))
    bad("tls", "enabled needs certificate_file and private_key_file (PEM)");
  if (!(request_timeout_s >= 1.0 && request_timeout_s <= 600.0)) {
    std::ostringstream m;
    m << "must be within [1, 600] s (got " << request_timeout_s << ")";
    bad("request_timeout_s", m.str());
  }
  return errors;
}

}  // namespace we::server
