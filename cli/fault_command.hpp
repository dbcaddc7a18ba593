#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace we::server {

struct FaultBenchCli {
  std::string config;
  std::string site;
  std::string profile = "outdoor";
  std::int64_t seed = 1;
  int rings = 6;
  double closure_s = 60.0;
  double duration_s = 30.0;         ///< each fault in force this long [s]
  std::vector<std::string> kinds;   ///< empty: every kind
  std::vector<std::string> phases;  ///< empty: every phase
  bool json = false;
  std::vector<std::string> overrides;
};

/// `wetexplorer bench faults`: each fault kind injected into a mission at
/// each phase (the second ring's navigating, targeting and sampling, the
/// start's positioning, the return), one mission per pair, and the table of
/// what the robot did against its rule. Exit 0 when every rule held.
int run_fault_bench(const FaultBenchCli& cli);

}  // namespace we::server
