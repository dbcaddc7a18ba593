#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "robot/site/site.hpp"
#include "server/app_config.hpp"

namespace we::server {

struct SimulateCli {
  std::string config;   ///< configuration file (robot geometry and the sim section)
  std::string site;     ///< site file; default: the config's site_file
  std::string profile;  ///< indoor, outdoor or a profile .yaml; default: the config's sim.profile
  std::int64_t seed = -1;  ///< -1: the config's sim.seed
  std::string route = "loop7m";
  double duration_s = 60.0;
  bool json = false;
  std::string frames_dir;  ///< when set: poll every camera at the end, write PNGs here
  std::vector<std::string> overrides;
};

/// The configuration and site a twin command runs on: `config` with
/// `overrides`, the profile and seed (when given), and `site_file` (default:
/// the config's). On an error prints it, as `wetexplorer <command>: ...`, and
/// returns false.
bool load_twin_setup(const char* command, const std::string& config, const std::string& site_file,
                     const std::string& profile, std::int64_t seed,
                     std::vector<std::string> overrides, AppConfig& cfg, site::Site& site);

/// `wetexplorer simulate`: drives a scripted route in the twin in lockstep and
/// prints what happened (one JSON object with --json); returns the exit code.
int run_simulate(const SimulateCli& cli);

}  // namespace we::server
