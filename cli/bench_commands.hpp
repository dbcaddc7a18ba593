#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace we::server {

struct PlanningBenchCli {
  bool json = false;
  int pairs = 50;
  std::uint64_t seed = 1;
  double ompl_fixed_budget_s = 1.0;
  bool no_ompl = false;
  std::string config;
};

struct LocalizationBenchCli {
  bool json = false;
  int runs = 3;
  std::uint64_t seed = 1;
  double duration_s = 60.0;
  std::string route = "loop7m";     ///< loop7m (the paper's) or grid5m (turns on the spot)
  std::string profile = "outdoor";  ///< the paper's fen; indoor has no RTK at all
  std::string config;
  std::vector<std::string> overrides;  ///< --set KEY=VALUE, laid over the config
};

/// `wetexplorer bench localization`: the paper's localization table in the
/// twin (the outdoor profile unless told otherwise); returns the process exit code.
int run_localization_bench(const LocalizationBenchCli& cli);

struct RegistrationBenchCli {
  bool json = false;
  int setups = 10;
  int runs = 10;
  std::uint64_t seed = 1;
  std::string config;
};

/// `wetexplorer bench registration`: the paper's registration table in the
/// twin, indoor and outdoor profiles; returns the process exit code.
int run_registration_bench(const RegistrationBenchCli& cli);

struct NavigationBenchCli {
  bool json = false;
  int missions = 100;
  std::uint64_t seed = 1;
  std::string profile = "outdoor";  ///< indoor (no RTK, the lab floor) or outdoor (the fen)
  std::string site;                 ///< default: the config's site file (the paper's grid)
  std::string config;
};

/// `wetexplorer bench navigation`: the paper's navigation table in the twin;
/// returns the process exit code.
int run_navigation_bench(const NavigationBenchCli& cli);

struct FluxBenchCli {
  bool json = false;
  int closures = 200;
  std::uint64_t seed = 1;
  double closure_s = 0.0;           ///< 0: the config's sampling.closure_s
  std::string profile = "outdoor";  ///< the twin's profile (indoor: no sun)
  std::string config;
  std::vector<std::string> overrides;  ///< --set KEY=VALUE, laid over the config
};

/// `wetexplorer bench flux`: closures on the twin's chamber through the
/// robot's flux analysis, graded against the undisturbed flux; returns the
/// process exit code.
int run_flux_bench(const FluxBenchCli& cli);

/// `wetexplorer bench planning`: prints a table (or JSON with --json);
/// returns the process exit code.
int run_planning_bench(const PlanningBenchCli& cli);

}  // namespace we::server
