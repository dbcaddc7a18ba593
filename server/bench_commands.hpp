#pragma once

#include <cstdint>
#include <string>

namespace we::server {

struct PlanningBenchCli {
  bool json = false;
  int pairs = 50;
  std::uint64_t seed = 1;
  double ompl_fixed_budget_s = 1.0;
  bool no_ompl = false;
  std::string config;
};

/// `wetexplorer bench planning`: prints a table (or JSON with --json);
/// returns the process exit code.
int run_planning_bench(const PlanningBenchCli& cli);

}  // namespace we::server
