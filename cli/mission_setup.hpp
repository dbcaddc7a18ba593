#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "robot/bench/mission_simulation.hpp"
#include "server/app_config.hpp"

namespace we::server {

class MissionDb;

/// One mission's twin and robot as the configuration builds them, on the
/// site's first `rings` rings (0: all); empty after saying why on stderr.
/// (simulate mission, bench mission, bench faults.)
std::optional<bench::MissionSimulationOptions> mission_setup(
    const char* command, const std::string& config, const std::string& site_file,
    const std::string& profile, std::int64_t seed, std::vector<std::string> overrides, int rings,
    AppConfig& cfg);

/// Routes the run's records into `db` and its disk_full fault and record
/// audit through it.
void attach(MissionDb& db, bench::MissionSimulationOptions& opt);

/// A database file in the system's temporary folder, removed with its WAL
/// files when this goes.
struct TempDbFile {
  TempDbFile();
  ~TempDbFile();
  TempDbFile(const TempDbFile&) = delete;
  TempDbFile& operator=(const TempDbFile&) = delete;
  std::filesystem::path path;
};

/// One graded fault as JSON (simulate mission --faults, bench faults).
nlohmann::json fault_json(const bench::FaultOutcome& f);
/// "navigating > waiting_gnss > navigating > ... ; completed; 6 of 6 rings done".
std::string fault_did(const bench::FaultOutcome& f);

}  // namespace we::server
