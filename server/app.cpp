#include "server/app.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>

#include "db/database.hpp"
#include "db/migrations.hpp"
#include "db/site_repository.hpp"
#include "robot/sim/twin.hpp"
#include "server/api/json_codec.hpp"
#include "server/version.hpp"

namespace we::server {

App::App(const AppConfig& config, const std::filesystem::path& exe_dir) : config_(config) {
  // The file is the twin's world (with the true fluxes under its collars);
  // the robot works from what the database stored.
  const site::Site world = config::load_site_file(config.robot.site_file);
  site::Site site = world;

  // The site goes through the database, so what the robot and the API use is
  // what was stored.
  {
    db::Database database(config.database.path);
    const int version = db::migrate(database);
    spdlog::info("database {} at schema version {}", config.database.path.string(), version);
    db::SiteRepository sites(database);
    sites.upsert(site);
    site = *sites.load(site.name);
  }
  writer_ = std::make_unique<db::RecordWriter>(config.database.path, config.database.writer);

  if (!config.robot.simulate) {
    throw std::invalid_argument(
        "sim.enabled: false needs hardware drivers, which this build does not have yet; set "
        "sim.enabled: true");
  }
  auto sim_clock = std::make_unique<time::SimClock>();
  auto twin = std::make_unique<sim::Twin>(config.robot.twin, config.robot.robot.kinematics,
                                          world.start_pose, world);
  robot_ = std::make_unique<runtime::Robot>(config.robot.robot, site, std::move(twin), *sim_clock,
                                            writer_.get());
  clock_ = std::move(sim_clock);

  ServerParams sp = config.server;
  if (sp.web_root.empty()) sp.web_root = exe_dir / "web";
  if (!std::filesystem::is_regular_file(sp.web_root / "index.html")) {
    spdlog::warn("no dashboard at {} (build it with the web target); the API still works",
                 sp.web_root.string());
  }
  reader_ = std::make_unique<db::HistoryReader>(config.database.path);
  mission_port_ = make_robot_mission_port(robot_->handle());
  scheduler_ = std::make_unique<ScheduleService>(config.database.path, *mission_port_,
                                                 ScheduleService::Clock{}, config.scheduler);
  auth_ = std::make_unique<AuthService>(config.database.path, config.auth);
  AppInfo info{kVersion, site.name, site, reader_.get()};
  info.default_closure_s = config.robot.robot.sampling.closure_s;
  info.default_dead_band_s = config.robot.robot.sampling.flux.dead_band_s;
  info.schedules = scheduler_.get();
  info.config_json = nlohmann::json{{"file", config.file.string()},
                                    {"config", nlohmann::json::parse(config.effective_json)}}
                         .dump();
  info.auth = auth_.get();
  server_ = std::make_unique<Server>(sp, robot_->handle(), std::move(info));
}

App::~App() { stop(); }

std::uint16_t App::start() {
  robot_->start();
  scheduler_->start();
  auth_->start();
  return server_->start();
}

void App::stop() {
  if (stopped_) return;
  stopped_ = true;
  if (server_) server_->stop();
  if (reader_) reader_->stop();
  if (scheduler_) scheduler_->stop();
  if (auth_) auth_->stop();
  if (robot_) robot_->stop();
  if (writer_) {
    writer_->stop();
    const auto s = writer_->stats();
    spdlog::info(
        "database: {} poses, {} events, {} gas samples, {} fluxes written in {} batches; {} "
        "dropped or lost",
        s.of(db::RecordKind::kPose).written, s.of(db::RecordKind::kEvent).written,
        s.of(db::RecordKind::kGasSample).written, s.of(db::RecordKind::kFlux).written, s.batches,
        s.dropped());
  }
}

}  // namespace we::server
