#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "robot/runtime/robot_handle.hpp"
#include "server/api/server_params.hpp"

namespace we::server {

/// The REST + WebSocket server (Boost.Beast on an io_context). It reaches
/// the robot only through RobotHandle.
class Server {
 public:
  /// Throws std::invalid_argument for invalid params.
  Server(const ServerParams& params, runtime::RobotHandle robot, AppInfo info);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds, listens and starts the io threads. Returns the bound port.
  /// Throws std::runtime_error naming the address when it cannot bind.
  std::uint16_t start();
  /// Stops accepting, closes WebSockets with "going away", joins. Idempotent.
  void stop();
  /// Counters for tests and /api/v1/status.
  std::size_t websocket_clients() const;
  std::uint64_t telemetry_dropped() const;
  int connections() const;                    ///< open HTTP and WebSocket connections
  std::uint64_t refused_connections() const;  ///< closed at accept: max_connections reached

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace we::server
