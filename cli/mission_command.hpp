#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace we::server {

struct MissionCli {
  std::string config;       ///< configuration file
  std::string site;         ///< site file; default: the config's site_file
  std::string profile;      ///< indoor or outdoor (sim.profile); default: the config's
  std::int64_t seed = -1;   ///< -1: the config's sim.seed
  int rings = 0;            ///< the site's first N rings, in order; 0: all of them
  double closure_s = -1.0;  ///< < 0: the config's sampling.closure_s
  int retries = 1;
  bool no_return = false;
  std::vector<std::string> order;  ///< ring names in visit order; replaces --rings
  bool optimise_order = false;     ///< the robot orders them by planned path cost
  std::string db;                  ///< when set: the whole run is stored in this SQLite file
  std::string faults;  ///< a fault schedule file (config::load_fault_file); graded in the output
  bool json = false;
  std::vector<std::string> overrides;
};

/// `wetexplorer simulate mission`: one mission, headless in lockstep on the
/// twin, graded against its truth; prints the result (JSON with --json).
int run_simulate_mission(const MissionCli& cli);

struct MissionBenchCli {
  std::string config;
  std::string site;
  std::string profile = "outdoor";  ///< indoor or outdoor
  int missions = 100;
  std::int64_t seed = 1;  ///< mission k runs on seed + k
  int rings = 0;          ///< the site's first N rings; 0: all
  /// Closure time [s]: placement and sealing do not depend on it, so the
  /// bench closes for a minute unless told otherwise.
  double closure_s = 60.0;
  bool json = false;
  std::vector<std::string> overrides;
};

/// `wetexplorer bench mission`: `missions` whole missions on as many seeds,
/// perception in the loop, every touch-down graded against the twin's true
/// ring: placement mean, median, p95 and max, sealed share, contacts,
/// against the targets (indoor <= 5 mm mean, outdoor <= 10 mm,
/// every ring sealed).
int run_mission_bench(const MissionBenchCli& cli);

}  // namespace we::server
