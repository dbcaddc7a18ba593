#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>

#include "db/history_reader.hpp"
#include "db/record_writer.hpp"
#include "robot/runtime/robot.hpp"
#include "robot/time/clock.hpp"
#include "server/api/auth_service.hpp"
#include "server/api/schedule_service.hpp"
#include "server/app_config.hpp"
#include "server/http/server.hpp"

namespace we::server {

/// The composition root of `wetexplorer serve`: database (migrated, site
/// stored), batched record writer, the robot on the twin, the scheduler,
/// and the server.
class App {
 public:
  /// Builds everything; throws on bad configuration or an unusable database.
  App(const AppConfig& config, const std::filesystem::path& exe_dir);
  ~App();

  /// Starts the robot loop and the server; returns the bound port.
  std::uint16_t start();
  /// Stops the server and its database reader, then the robot (motors
  /// zero), then flushes the database.
  void stop();

  runtime::RobotHandle robot() const { return robot_->handle(); }
  db::WriterStats writer_stats() const { return writer_->stats(); }
  const site::Site& site() const { return robot_->site(); }
  const AppConfig& config() const { return config_; }
  /// The one-time secret that creates the first admin (POST
  /// /api/v1/auth/setup) while the database has no user; "" once it has one.
  std::string setup_secret() const { return auth_->setup_secret(); }

 private:
  AppConfig config_;
  std::unique_ptr<time::Clock> clock_;
  std::unique_ptr<db::RecordWriter> writer_;
  std::unique_ptr<runtime::Robot> robot_;
  std::unique_ptr<db::HistoryReader> reader_;   // outlives the server whose routes use it
  std::unique_ptr<MissionPort> mission_port_;   // the scheduler's view of the robot
  std::unique_ptr<ScheduleService> scheduler_;  // likewise
  std::unique_ptr<AuthService> auth_;           // likewise
  std::unique_ptr<Server> server_;
  bool stopped_ = false;
};

}  // namespace we::server
