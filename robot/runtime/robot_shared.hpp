#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>

#include "robot/mapping/costmap.hpp"
#include "robot/navigation/planning_service.hpp"
#include "robot/runtime/robot_handle.hpp"
#include "robot/runtime/types.hpp"
#include "robot/time/periodic_executor.hpp"

namespace we::runtime {

/// State shared between the Robot (loop thread) and its handles (any thread).
/// Internal to runtime; outlives the Robot while handles exist.
struct RobotShared {
  std::mutex mutex;
  Telemetry latest;
  std::map<std::uint64_t, RobotHandle::TelemetryFn> telemetry_subs;
  std::map<std::uint64_t, RobotHandle::EventFn> event_subs;
  std::uint64_t next_id = 1;
  /// Set while the Robot lives; commands are posted onto its executor
  /// under their id.
  std::function<void(std::uint64_t, const Command&)> post_to_loop;
  std::uint64_t next_command_id = 1;
  /// One-shot outcome callbacks of tracked commands, by command id.
  std::map<std::uint64_t, RobotHandle::OutcomeFn> pending_outcomes;
  std::map<std::uint64_t, RobotHandle::OutcomeFn> outcome_subs;
  time::PeriodicExecutor* executor = nullptr;
  std::shared_ptr<const mapping::Costmap> costmap;
  double max_teleop_speed_mps = 0.0;
  double max_teleop_yaw_rate_rps = 0.0;
  /// The robot's site as it is now (taught rings included); replaced, never changed.
  std::shared_ptr<const site::Site> site;
  /// Surveyed ring positions by name (map [m]), for validating goals.
  std::map<std::string, geometry::Vec2> rings;
  /// The robot's planning worker while the Robot lives (plan previews).
  navigation::PlanningService* planning = nullptr;
  /// The path being followed and its sequence number.
  std::shared_ptr<const planning::Path> navigation_path;
  std::uint64_t navigation_path_seq = 0;
};

}  // namespace we::runtime
