#include "cli/mission_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli/mission_db.hpp"
#include "cli/mission_setup.hpp"
#include "cli/simulate_command.hpp"
#include "db/database.hpp"
#include "db/migrations.hpp"
#include "db/record_writer.hpp"
#include "db/site_repository.hpp"
#include "robot/bench/mission_simulation.hpp"
#include "robot/common/stats.hpp"
#include "robot/config/robot_config.hpp"
#include "server/app_config.hpp"

namespace we::server {

namespace {

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json flux_json(const bench::FluxVsTruth& f) {
  return {{"measured", number_or_null(f.measured)}, {"true", number_or_null(f.truth)}};
}

}  // namespace

std::optional<bench::MissionSimulationOptions> mission_setup(
    const char* command, const std::string& config, const std::string& site_file,
    const std::string& profile, std::int64_t seed, std::vector<std::string> overrides, int rings,
    AppConfig& cfg) {
  site::Site site;
  // Indoors there is no sky: the mission starts from odometry.
  if (profile == "indoor") overrides.push_back("mission.require_rtk=false");
  if (!load_twin_setup(command, config, site_file, profile, seed, std::move(overrides), cfg, site))
    return std::nullopt;
  if (rings < 0 || rings > static_cast<int>(site.rings.size())) {
    std::cerr << "wetexplorer " << command << ": --rings must be within [1, " << site.rings.size()
              << "] for site '" << site.name << "' (got " << rings << ")\n";
    return std::nullopt;
  }
  bench::MissionSimulationOptions opt;
  opt.robot = cfg.robot.robot;
  opt.twin = cfg.robot.twin;
  opt.site = site;
  opt.spec.site = site.name;
  const std::size_t n = rings == 0 ? site.rings.size() : static_cast<std::size_t>(rings);
  for (std::size_t i = 0; i < n; ++i) opt.spec.rings.push_back(site.rings[i].name);
  return opt;
}

int run_simulate_mission(const MissionCli& cli) {
  AppConfig cfg;
  auto setup = mission_setup("simulate mission", cli.config, cli.site, cli.profile, cli.seed,
                             cli.overrides, cli.rings, cfg);
  if (!setup) return 2;
  auto& opt = *setup;
  const auto& site = opt.site;
  if (!cli.order.empty()) {
    for (const auto& name : cli.order) {
      if (site.find_ring(name) == nullptr) {
        std::cerr << "wetexplorer simulate mission: --order: site '" << site.name
                  << "' has no ring '" << name << "'\n";
        return 2;
      }
    }
    opt.spec.rings = cli.order;
  }
  opt.spec.optimise_order = cli.optimise_order;
  opt.spec.closure_s = cli.closure_s >= 0.0 ? cli.closure_s : cfg.robot.robot.sampling.closure_s;
  opt.spec.dead_band_s = cfg.robot.robot.sampling.flux.dead_band_s;
  opt.spec.retries_per_ring = cli.retries;
  opt.spec.return_to_start = !cli.no_return;
  if (auto errors = opt.spec.validate(); !errors.empty()) {
    std::cerr << "wetexplorer simulate mission: " << errors.front() << "\n";
    return 2;
  }

  if (!cli.faults.empty()) {
    try {
      opt.faults = config::load_fault_file(cli.faults);
    } catch (const config::ConfigError& e) {
      std::cerr << "wetexplorer simulate mission: " << e.what() << "\n";
      return 2;
    }
  }
  // A fault run always keeps its records in a database (a temporary one
  // without --db): "every acknowledged record kept" is checked on a file.
  std::optional<TempDbFile> temp_db;
  std::string db_path = cli.db;
  if (db_path.empty() && !opt.faults.empty()) db_path = temp_db.emplace().path.string();
  std::unique_ptr<MissionDb> database;
  if (!db_path.empty()) {
    try {
      const bool disk_full =
          std::any_of(opt.faults.begin(), opt.faults.end(),
                      [](const sim::FaultSpec& f) { return f.kind == sim::FaultKind::kDiskFull; });
      database = std::make_unique<MissionDb>(db_path, site, cfg.database.writer, disk_full);
    } catch (const std::exception& e) {
      std::cerr << "wetexplorer simulate mission: " << db_path << ": " << e.what() << "\n";
      return 2;
    }
    attach(*database, opt);
  }
  const auto res = bench::run_mission_simulation(opt);
  std::uint64_t db_dropped = 0;
  if (database) {
    const std::string lost = database->audit();  // the run's own, once
    db_dropped = database->dropped();
    if (!lost.empty()) {
      std::cerr << "wetexplorer simulate mission: " << db_path << ": " << lost << "\n";
      return 1;
    }
  }

  nlohmann::json rings = nlohmann::json::array();
  for (const auto& r : res.rings) {
    rings.push_back(
        {{"ring", r.ring},
         {"status", r.status},
         {"reached", r.reached},
         {"staging_time_s", r.staging_time_s >= 0.0 ? nlohmann::json(r.staging_time_s) : nullptr},
         {"targeting", r.targeting},
         {"placement_error_mm",
          r.placement_error_mm >= 0.0 ? nlohmann::json(r.placement_error_mm) : nullptr},
         {"estimated_placement_error_mm", r.estimated_placement_error_mm >= 0.0
                                              ? nlohmann::json(r.estimated_placement_error_mm)
                                              : nullptr},
         {"sealed", r.sealed},
         {"attempts", r.attempts},
         {"reseated", r.reseated},
         {"fault", r.fault},
         {"fluxes",
          {{"co2", flux_json(r.co2)}, {"ch4", flux_json(r.ch4)}, {"n2o", flux_json(r.n2o)}}}});
  }
  nlohmann::json out{{"status", res.status},
                     {"message", res.message},
                     {"profile", cli.profile.empty() ? "config" : cli.profile},
                     {"seed", cfg.robot.twin.seed},
                     {"rings", rings},
                     {"sealed", res.sealed},
                     {"collisions", res.collisions},
                     {"no_go_entries", res.no_go_entries},
                     {"sim_seconds", res.sim_seconds},
                     {"wall_seconds", res.wall_seconds},
                     {"realtime_factor", res.realtime_factor},
                     {"battery_used_wh", res.battery_used_wh},
                     {"distance_m", res.distance_m},
                     {"max_map_error_m", res.max_map_error_m},
                     {"max_map_error_t_s", res.max_map_error_t_s},
                     {"final_map_error_m", res.final_map_error_m}};
  if (database && !cli.db.empty()) out["db"] = {{"path", cli.db}, {"records_dropped", db_dropped}};
  out["driven_chamber_down_m"] = res.driven_chamber_down_m;
  nlohmann::json faults = nlohmann::json::array();
  for (const auto& f : res.faults) faults.push_back(fault_json(f));
  if (!opt.faults.empty()) out["faults"] = faults;
  nlohmann::json contacts = nlohmann::json::array();
  for (const auto& c : res.contacts)
    contacts.push_back(
        {{"t_s", c.t_s}, {"kind", c.kind}, {"what", c.what}, {"mission_state", c.mission_state}});
  out["contacts"] = contacts;
  if (cli.json) {
    std::cout << out.dump() << "\n";
  } else {
    std::printf("mission %s: %s\n", res.status.c_str(), res.message.c_str());
    std::printf("%-6s %-8s %8s %-18s %9s %6s %3s %12s %12s\n", "ring", "status", "staging",
                "targeting", "place_mm", "sealed", "n", "co2 meas", "co2 true");
    for (const auto& r : res.rings) {
      std::printf("%-6s %-8s %8.1f %-18s %9.1f %6s %3d %12.4f %12.4f\n", r.ring.c_str(),
                  r.status.c_str(), r.staging_time_s, r.targeting.c_str(), r.placement_error_mm,
                  r.sealed ? "yes" : "no", r.attempts, r.co2.measured, r.co2.truth);
    }
    std::printf(
        "%d of %zu sealed, %d collisions, %d no-go entries, %.0f s simulated in %.1f s "
        "(%.0fx real time), %.1f Wh; map estimate off the truth by %.3f m at worst, %.3f m "
        "at the end\n",
        res.sealed, res.rings.size(), res.collisions, res.no_go_entries, res.sim_seconds,
        res.wall_seconds, res.realtime_factor, res.battery_used_wh, res.max_map_error_m,
        res.final_map_error_m);
    for (const auto& f : res.faults)
      std::printf("fault %s: %s -> %s\n", f.spec.describe().c_str(), fault_did(f).c_str(),
                  f.met ? "rule met" : ("rule broken: " + f.why).c_str());
  }
  if (!opt.faults.empty()) {
    const bool all_met =
        std::all_of(res.faults.begin(), res.faults.end(), [](const auto& f) { return f.met; });
    return all_met ? 0 : 1;
  }
  return res.status == "completed" ? 0 : 1;
}

int run_mission_bench(const MissionBenchCli& cli) {
  using common::quantile;
  if (cli.profile != "indoor" && cli.profile != "outdoor") {
    std::cerr << "wetexplorer bench mission: --profile must be indoor or outdoor (got '"
              << cli.profile << "')\n";
    return 2;
  }
  std::vector<double> placement_mm;
  std::vector<double> realtime;
  std::vector<double> map_error_m;  // each mission's worst
  int rings = 0, sealed = 0, completed = 0, contacts = 0, reseated = 0;
  double sim_s = 0.0, wall_s = 0.0;
  nlohmann::json missions = nlohmann::json::array();
  for (int k = 0; k < cli.missions; ++k) {
    AppConfig cfg;
    const std::int64_t seed = cli.seed + k;
    auto setup = mission_setup("bench mission", cli.config, cli.site, cli.profile, seed,
                               cli.overrides, cli.rings, cfg);
    if (!setup) return 2;
    auto& opt = *setup;
    opt.spec.closure_s = cli.closure_s;
    opt.spec.dead_band_s = std::min(cfg.robot.robot.sampling.flux.dead_band_s, 0.5 * cli.closure_s);
    if (auto errors = opt.spec.validate(); !errors.empty()) {
      std::cerr << "wetexplorer bench mission: " << errors.front() << "\n";
      return 2;
    }
    const auto res = bench::run_mission_simulation(opt);
    int mission_sealed = 0;
    double worst_mm = 0.0;
    for (const auto& r : res.rings) {
      ++rings;
      if (r.sealed) ++mission_sealed;
      if (r.reseated) ++reseated;
      if (r.placement_error_mm >= 0.0) {
        placement_mm.push_back(r.placement_error_mm);
        worst_mm = std::max(worst_mm, r.placement_error_mm);
      }
    }
    sealed += mission_sealed;
    completed += res.status == "completed" ? 1 : 0;
    contacts += static_cast<int>(res.contacts.size());
    sim_s += res.sim_seconds;
    wall_s += res.wall_seconds;
    realtime.push_back(res.realtime_factor);
    map_error_m.push_back(res.max_map_error_m);
    missions.push_back({{"seed", seed},
                        {"status", res.status},
                        {"sealed", mission_sealed},
                        {"rings", res.rings.size()},
                        {"worst_placement_mm", worst_mm},
                        {"max_map_error_m", res.max_map_error_m},
                        {"contacts", res.contacts.size()}});
    if (!cli.json)
      std::fprintf(stderr, "mission %d/%d (seed %lld): %s, %d of %zu sealed, worst %.1f mm\n",
                   k + 1, cli.missions, static_cast<long long>(seed), res.status.c_str(),
                   mission_sealed, res.rings.size(), worst_mm);
  }
  double mean = 0.0;
  for (const double v : placement_mm) mean += v;
  mean = placement_mm.empty() ? std::numeric_limits<double>::quiet_NaN()
                              : mean / static_cast<double>(placement_mm.size());
  const double target_mm = cli.profile == "indoor" ? 5.0 : 10.0;
  const double sealed_share = rings > 0 ? static_cast<double>(sealed) / rings : 0.0;
  const bool met = rings > 0 && std::isfinite(mean) && mean <= target_mm && sealed == rings;
  nlohmann::json out = {
      {"profile", cli.profile},
      {"missions", cli.missions},
      {"completed", completed},
      {"rings", rings},
      {"sealed", sealed},
      {"sealed_share", sealed_share},
      {"reseated", reseated},
      {"contacts", contacts},
      {"placement_mm",
       {{"mean", number_or_null(mean)},
        {"median", number_or_null(quantile(placement_mm, 0.5))},
        {"p95", number_or_null(quantile(placement_mm, 0.95))},
        {"max", number_or_null(quantile(placement_mm, 1.0))},
        {"n", placement_mm.size()}}},
      {"max_map_error_m",
       {{"median", number_or_null(quantile(map_error_m, 0.5))},
        {"max", number_or_null(quantile(map_error_m, 1.0))}}},
      {"target", {{"placement_mean_mm", target_mm}, {"sealed_share", 1.0}, {"met", met}}},
      {"sim_seconds", sim_s},
      {"wall_seconds", wall_s},
      {"realtime_factor_median", number_or_null(quantile(realtime, 0.5))},
      {"per_mission", missions}};
  if (cli.json) {
    std::cout << out.dump() << "\n";
  } else {
    std::printf("%-8s %8s %6s %7s %9s %9s %9s %9s %8s %6s\n", "profile", "missions", "rings",
                "sealed", "mean_mm", "median_mm", "p95_mm", "max_mm", "contacts", "target");
    std::printf("%-8s %8d %6d %6.1f%% %9.2f %9.2f %9.2f %9.2f %8d %6s\n", cli.profile.c_str(),
                cli.missions, rings, 100.0 * sealed_share, mean, quantile(placement_mm, 0.5),
                quantile(placement_mm, 0.95), quantile(placement_mm, 1.0), contacts,
                met ? "met" : "missed");
    std::printf("map estimate off the truth, each mission's worst: median %.3f m, max %.3f m\n",
                quantile(map_error_m, 0.5), quantile(map_error_m, 1.0));
  }
  return 0;
}

}  // namespace we::server
