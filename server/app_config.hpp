#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "db/record_writer.hpp"
#include "robot/config/robot_config.hpp"
#include "server/api/auth_service.hpp"
#include "server/api/schedule_service.hpp"
#include "server/http/server.hpp"

namespace we::server {

struct DatabaseConfig {
  std::filesystem::path path =
      "wetexplorer.db";  ///< SQLite file; relative to the working directory
  db::WriterParams writer;
};

/// Everything in config/wetexplorer.yaml.
struct AppConfig {
  std::filesystem::path file;  ///< the file it was read from
  config::RobotConfig robot;
  ServerParams server;
  AuthParams auth;  ///< server.auth
  DatabaseConfig database;
  ScheduleServiceParams scheduler;
  std::string log_level = "info";
  /// The file with the overrides applied, as JSON (GET /api/v1/config).
  std::string effective_json;
};

/// Reads `file`, applies `overrides` ("key.path=value", in order) and maps the
/// result onto the parts' Params. Throws config::ConfigError listing every
/// problem with its YAML path and value.
AppConfig load_app_config(const std::filesystem::path& file,
                          const std::vector<std::string>& overrides = {});

/// config/wetexplorer.yaml under the working directory, else beside or above
/// the executable's folder. Empty when none exists.
std::filesystem::path find_default_config(const std::filesystem::path& exe_dir);

}  // namespace we::server
