#pragma once

#include <chrono>
#include <filesystem>

#include "robot/runtime/robot_handle.hpp"
#include "server/server.hpp"
#include "server/telemetry_hub.hpp"

namespace we::server {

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
};

}  // namespace we::server
