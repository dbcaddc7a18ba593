#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "robot/runtime/robot.hpp"
#include "robot/sim/twin.hpp"

namespace we::bench {

/// The paper's navigation table in the twin (Table "Navigation and Placement
/// Validation Targets"): each mission starts at a seeded random free pose on
/// the ring grid, drives to a random ring's staging pose, aligns the TCP
/// over it with perception in the loop and lowers the chamber; the twin's
/// ground truth grades it.
struct NavigationBenchmarkOptions {
  std::string profile = "outdoor";  ///< a label for the report
  runtime::RobotParams robot;       ///< as the configuration builds it (lockstep is forced)
  sim::TwinParams twin;             ///< the noise profile's twin (its seed is per mission)
  site::Site site;                  ///< the ring grid with its obstacles
  int missions = 100;
  std::uint64_t seed = 1;            ///< mission i uses seed + i
  double start_margin_m = 0.0;       ///< starts are drawn over the rings' extent grown by this [m]
  double mission_timeout_s = 240.0;  ///< simulated seconds before a mission counts as failed
  std::function<void(int done, int total)> progress;
};

struct NavigationMission {
  std::string ring;
  geometry::Pose2 start;
  std::string outcome;               ///< the navigator's: reached, blocked, no_path, timeout, ...
  std::string targeting;             ///< registered, centroid_fallback, taught_position
  std::string message;               ///< the navigator's last word
  double straight_distance_m = 0.0;  ///< start to the staging pose
  double path_length_m = 0.0;        ///< as planned (the first plan)
  double staging_time_s = -1.0;      ///< command to the staging pose [s]; -1 never
  double tcp_error_mm = -1.0;        ///< touch-down to the commanded target's true position
  double tcp_truth_error_mm = -1.0;  ///< touch-down to the true ring
  bool sealed = false;
  int collisions = 0;
  int no_go_entries = 0;
  int replans = 0;
  double sim_s = 0.0;
};

struct NavigationBenchmarkResult {
  std::vector<NavigationMission> missions;
  int missions_run = 0;
  double obstacle_avoidance_success = 0.0;  ///< missions without contact or no-go entry
  int collisions = 0;
  int no_go_entries = 0;
  double reached = 0.0;  ///< missions whose chamber came down
  double time_to_staging_s_mean = 0.0;
  double time_to_staging_s_sigma = 0.0;
  double straight_distance_m_mean = 0.0;
  double path_length_m_mean = 0.0;
  double tcp_error_mm_mean = 0.0;  ///< against the commanded target
  double tcp_error_mm_sigma = 0.0;
  double tcp_truth_error_mm_mean = 0.0;  ///< against the true ring
  double tcp_truth_error_mm_sigma = 0.0;
  double tcp_truth_error_mm_max = 0.0;
  double within_70mm = 0.0;  ///< of all missions
  double sealed = 0.0;
  int replans = 0;
  double wall_s = 0.0;
  double sim_s = 0.0;
};

/// The truth is read here and only here; the robot sees the twin's sensors.
NavigationBenchmarkResult run_navigation_benchmark(const NavigationBenchmarkOptions& opt);

}  // namespace we::bench
