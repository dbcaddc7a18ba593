#include "cli/simulate_command.hpp"

#include <openssl/evp.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "robot/config/robot_config.hpp"
#include "robot/sim/frame_io.hpp"
#include "robot/sim/route_runner.hpp"
#include "server/app_config.hpp"

namespace we::server {

namespace {

// SHA-256 through OpenSSL's EVP interface (libcrypto is already a dependency
// of the toolchain; a hand-written digest would be one more thing to trust).
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new(), &EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1)
      throw std::runtime_error("OpenSSL: cannot initialise SHA-256");
  }
  void update(const void* data, std::size_t size) { EVP_DigestUpdate(ctx_.get(), data, size); }
  std::string hex() {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    EVP_DigestFinal_ex(ctx_.get(), md, &len);
    std::string out;
    char buf[3];
    for (unsigned int i = 0; i < len; ++i) {
      std::snprintf(buf, sizeof buf, "%02x", md[i]);
      out += buf;
    }
    return out;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx_;
};

}  // namespace

bool load_twin_setup(const char* command, const std::string& config, const std::string& site_file,
                     const std::string& profile, std::int64_t seed,
                     std::vector<std::string> overrides, AppConfig& cfg, site::Site& site) {
  if (!profile.empty()) overrides.push_back("sim.profile=" + profile);
  if (seed >= 0) overrides.push_back("sim.seed=" + std::to_string(seed));
  try {
    if (config.empty()) throw std::runtime_error("no configuration file found; pass --config");
    cfg = load_app_config(config, overrides);
    site = config::load_site_file(site_file.empty() ? cfg.robot.site_file
                                                    : std::filesystem::path(site_file));
  } catch (const config::ConfigError& e) {
    std::cerr << "wetexplorer " << command << ": invalid configuration or site\n"
              << e.what() << "\n";
    return false;
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer " << command << ": " << e.what() << "\n";
    return false;
  }
  return true;
}

int run_simulate(const SimulateCli& cli) {
  AppConfig cfg;
  site::Site site;
  if (!load_twin_setup("simulate", cli.config, cli.site, cli.profile, cli.seed, cli.overrides, cfg,
                       site))
    return 2;
  const auto route = sim::scripted_route(cli.route, site.start_pose);
  if (route.empty()) {
    std::cerr << "wetexplorer simulate: unknown route '" << cli.route << "' (expected one of "
              << sim::kScriptedRoutes << ")\n";
    return 2;
  }
  if (!(cli.duration_s > 0.0)) {
    std::cerr << "wetexplorer simulate: --duration must be > 0 s\n";
    return 2;
  }

  const kinematics::TrackedKinematics kinematics(cfg.robot.robot.kinematics);
  sim::Twin twin(cfg.robot.twin, cfg.robot.robot.kinematics, site.start_pose, site);
  Sha256 hash;
  sim::RouteObserver observer;
  // The hash covers the true 3D pose at every physics step, as raw doubles:
  // any change in the trajectory, down to the last bit, changes it.
  observer.on_step = [&](const sim::GroundTruth& t) {
    const double v[] = {t.T_map_base.x,   t.T_map_base.y, t.z_m,
                        t.T_map_base.yaw, t.roll_rad,     t.pitch_rad};
    hash.update(v, sizeof v);
  };
  const auto t0 = std::chrono::steady_clock::now();
  const auto stats =
      sim::run_route(twin, kinematics, route, cli.duration_s, sim::ScriptedDriveParams{}, observer);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& truth = twin.ground_truth();
  const auto contacts = twin.take_contacts();

  nlohmann::json out{{"route", cli.route},
                     {"profile", cli.profile.empty() ? "config" : cli.profile},
                     {"seed", cfg.robot.twin.seed},
                     {"sim_seconds", stats.sim_seconds},
                     {"wall_seconds", wall_s},
                     {"realtime_factor", wall_s > 0.0 ? stats.sim_seconds / wall_s : 0.0},
                     {"physics_steps", stats.physics_steps},
                     {"collisions", truth.collisions},
                     {"no_go_entries", truth.no_go_entries},
                     {"distance_m", truth.distance_m},
                     {"laps", stats.laps},
                     {"imu_samples", stats.imu_samples},
                     {"encoder_samples", stats.encoder_samples},
                     {"gnss_bytes", stats.gnss_bytes},
                     {"final_pose",
                      {{"x_m", truth.T_map_base.x},
                       {"y_m", truth.T_map_base.y},
                       {"z_m", truth.z_m},
                       {"yaw_rad", truth.T_map_base.yaw}}},
                     {"trajectory_sha256", hash.hex()}};
  nlohmann::json events = nlohmann::json::array();
  for (const auto& c : contacts) {
    events.push_back(
        {{"t_s", time::to_seconds(c.stamp)},
         {"kind", c.kind == sim::ContactEvent::Kind::kCollision ? "collision" : "no_go_entry"},
         {"what", c.what}});
  }
  out["contacts"] = events;
  if (!cli.frames_dir.empty()) {
    nlohmann::json frames = nlohmann::json::array();
    for (auto* camera : twin.cameras()) {
      const auto t_render = std::chrono::steady_clock::now();
      const auto frame = camera->capture();
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_render)
              .count();
      if (!frame) continue;
      if (auto err = sim::write_rgbd_png(*frame, cli.frames_dir, camera->name()); !err.empty()) {
        std::cerr << "wetexplorer simulate: " << err << "\n";
        return 1;
      }
      frames.push_back({{"camera", camera->name()}, {"render_ms", ms}});
    }
    out["frames"] = frames;
  }
  if (cli.json) {
    std::cout << out.dump() << "\n";
    return 0;
  }
  std::printf("route %s, %.1f s simulated in %.3f s wall: %.0fx real time\n", cli.route.c_str(),
              stats.sim_seconds, wall_s, out["realtime_factor"].get<double>());
  std::printf("distance %.2f m, %d laps, %d collisions, %d no-go entries\n", truth.distance_m,
              stats.laps, truth.collisions, truth.no_go_entries);
  for (const auto& c : contacts)
    std::printf("  %8.2f s  %s\n", time::to_seconds(c.stamp), c.what.c_str());
  std::printf("trajectory sha256 %s\n", out["trajectory_sha256"].get<std::string>().c_str());
  return 0;
}

}  // namespace we::server
