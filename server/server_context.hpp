#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <mutex>

#include "robot/mapping/costmap.hpp"
#include "robot/planning/hybrid_a_star.hpp"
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

  /// One planner for the robot's costmap snapshot, built on the first plan
  /// request and rebuilt when the snapshot changes (its heuristic grid and
  /// footprint tables cost more than a plan on a large site). A planner is
  /// not thread-safe: hold the mutex while using it.
  struct Planning {
    std::mutex mutex;
    std::shared_ptr<const mapping::Costmap> map;
    std::unique_ptr<planning::HybridAStar> planner;
  } planning;
};

}  // namespace we::server
