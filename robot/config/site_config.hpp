#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "robot/config/yaml_reader.hpp"
#include "robot/sim/sim_faults.hpp"
#include "robot/site/site.hpp"

// The files people write by hand besides the configuration: site files and
// fault schedules. Their own library (we_config_site: yaml-cpp, the site,
// the time-zone check), so a fuzz target can take them without the robot.
namespace we::config {

/// Loads and validates a site file (config/sites/*.yaml). Positions may be in
/// map metres (x_m, y_m) or WGS84 (lat_deg, lon_deg). Throws ConfigError
/// listing every problem.
site::Site load_site_file(const std::filesystem::path& file);
/// The same from an already parsed document (tests, uploads).
site::Site read_site(const YAML::Node& root, const std::string& source);

/// A fault schedule (`wetexplorer simulate mission --faults FILE`): a
/// `faults:` list of {kind, phase, occurrence, at_s, duration_s, slip}
/// (sim::FaultSpec). Throws ConfigError listing every problem.
std::vector<sim::FaultSpec> load_fault_file(const std::filesystem::path& file);
std::vector<sim::FaultSpec> read_faults(const YAML::Node& root, const std::string& source);

}  // namespace we::config
