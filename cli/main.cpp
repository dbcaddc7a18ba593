// wetexplorer: the robot server. One binary, subcommands sharing the config
// and the core (DESIGN.md section 4a). Later issues add simulate, bench,
// gnss, flux, register and export; only working subcommands are listed.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/bench_commands.hpp"
#include "cli/db_commands.hpp"
#include "cli/fault_command.hpp"
#include "cli/flux_command.hpp"
#include "cli/gnss_command.hpp"
#include "cli/mission_command.hpp"
#include "cli/register_command.hpp"
#include "cli/simulate_command.hpp"
#include "cli/user_commands.hpp"
#include "robot/config/yaml_reader.hpp"
#include "server/app.hpp"
#include "server/app_config.hpp"
#include "server/version.hpp"

namespace {

struct ServeOptions {
  std::string config;
  std::vector<std::string> overrides;
  std::string db;
  int port = -1;
  double sim_speed = 0.0;
  std::string web_root;
  std::string log_level;
};

std::filesystem::path exe_dir(const char* argv0) {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) p = std::filesystem::absolute(argv0);
  return p.parent_path();
}

int serve(const ServeOptions& o, const std::filesystem::path& dir) {
  std::filesystem::path config =
      o.config.empty() ? we::server::find_default_config(dir) : std::filesystem::path(o.config);
  if (config.empty()) {
    std::cerr
        << "wetexplorer: no config/wetexplorer.yaml in the working directory or beside the binary; "
           "pass --config FILE\n";
    return 2;
  }
  std::vector<std::string> overrides = o.overrides;
  // Flags are shorthands for --set and win over it.
  if (!o.db.empty()) overrides.push_back("database.path=" + o.db);
  if (o.port >= 0) overrides.push_back("server.port=" + std::to_string(o.port));
  if (o.sim_speed > 0.0)
    overrides.push_back("robot.loop.executor.sim_speed=" + std::to_string(o.sim_speed));
  if (!o.web_root.empty()) overrides.push_back("server.web_root=" + o.web_root);
  if (!o.log_level.empty()) overrides.push_back("logging.level=" + o.log_level);

  we::server::AppConfig cfg;
  try {
    cfg = we::server::load_app_config(config, overrides);
  } catch (const we::config::ConfigError& e) {
    std::cerr << "wetexplorer: invalid configuration\n" << e.what() << "\n";
    return 2;
  }
  spdlog::set_level(spdlog::level::from_str(cfg.log_level));

  // Block the stop signals in every thread (they inherit the mask) and wait
  // for them here, so shutdown runs on the main thread in a defined order.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  try {
    we::server::App app(cfg, dir);
    const auto port = app.start();
    std::cout << "wetexplorer " << we::server::kVersion << ": site '" << app.site().name << "', "
              << (cfg.robot.simulate ? "simulated robot" : "robot") << ", listening on "
              << (cfg.server.tls.enabled ? "https://" : "http://")
              << (cfg.server.address == "0.0.0.0" ? "127.0.0.1" : cfg.server.address) << ":" << port
              << "/" << std::endl;
    if (const auto secret = app.setup_secret(); !secret.empty()) {
      // No user yet and no default password: this console is where the
      // first admin is made (README "Logins and roles").
      std::cout << "No users yet. Open the dashboard and create the first admin with the one-time "
                   "setup secret "
                << secret
                << "\n(or stop the server and run: wetexplorer user add NAME --role "
                   "admin --db "
                << cfg.database.path.string() << " --password-stdin)" << std::endl;
    }
    int sig = 0;
    sigwait(&signals, &sig);
    spdlog::info("signal {}: shutting down", sig);
    app.stop();
  } catch (const we::config::ConfigError& e) {
    std::cerr << "wetexplorer: invalid site or configuration\n" << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{
      "WetExplorer: autonomous greenhouse-gas sampling robot server (REST, WebSocket, dashboard)"};
  cli.set_version_flag("--version", std::string("wetexplorer ") + we::server::kVersion);
  cli.require_subcommand(0, 1);

  ServeOptions so;
  auto* serve_cmd = cli.add_subcommand(
      "serve", "Run the robot (digital twin by default) and the server (the default)");
  serve_cmd->add_option("--config", so.config,
                        "Configuration file (default: config/wetexplorer.yaml)");
  serve_cmd->add_option("--set", so.overrides,
                        "Override a config value: key.path=value (repeatable)");
  serve_cmd->add_option("--db", so.db, "SQLite database file (database.path)");
  serve_cmd->add_option("--port", so.port, "TCP port, 0 for any free one (server.port)")
      ->check(CLI::Range(0, 65535));
  serve_cmd
      ->add_option("--sim-speed", so.sim_speed,
                   "Simulated seconds per real second (robot.loop.executor.sim_speed)")
      ->check(CLI::PositiveNumber);
  serve_cmd->add_option("--web-root", so.web_root,
                        "Folder with the built dashboard (server.web_root)");
  serve_cmd->add_option("--log-level", so.log_level,
                        "trace, debug, info, warn, error or off (logging.level)");

  auto* bench_cmd = cli.add_subcommand(
      "bench", "Benchmarks that reproduce the paper's tables and performance figures");
  bench_cmd->require_subcommand(1);
  we::server::PlanningBenchCli pb;
  auto* planning_cmd = bench_cmd->add_subcommand(
      "planning",
      "Hybrid-A* against OMPL RRT*, BIT*, Informed RRT* on the paper's grid and a 100 m wetland");
  planning_cmd->add_flag("--json", pb.json, "Print one JSON object instead of a table");
  planning_cmd->add_option("--pairs", pb.pairs, "Seeded start/goal pairs per map")
      ->check(CLI::Range(1, 10000));
  planning_cmd->add_option("--seed", pb.seed, "Seed of the pairs and the generated wetland");
  planning_cmd->add_option("--ompl-budget-s", pb.ompl_fixed_budget_s, "Fixed OMPL time budget [s]")
      ->check(CLI::PositiveNumber);
  planning_cmd->add_flag("--no-ompl", pb.no_ompl, "Run Hybrid-A* only");
  planning_cmd->add_option("--config", pb.config, "Configuration file (for the site of map (a))");

  we::server::LocalizationBenchCli lb;
  auto* localization_cmd = bench_cmd->add_subcommand(
      "localization",
      "The paper's localization table: kinematics, odometry + IMU, + RTK GPS, raw GPS");
  localization_cmd->add_flag("--json", lb.json, "Print one JSON object instead of a table");
  localization_cmd->add_option("--runs", lb.runs, "Seeded loops (default 3)")
      ->check(CLI::Range(1, 100));
  localization_cmd->add_option("--seed", lb.seed, "Seed of the first run");
  localization_cmd->add_option("--duration", lb.duration_s, "Simulated seconds per run")
      ->check(CLI::PositiveNumber);
  localization_cmd->add_option("--route", lb.route, "loop7m (default, the paper's) or grid5m")
      ->check(CLI::IsMember({"loop7m", "grid5m"}));
  localization_cmd
      ->add_option("--profile", lb.profile,
                   "outdoor (default, an open field), wetland_edge (trees: RTK float and "
                   "outages) or indoor (no RTK)")
      ->check(CLI::IsMember({"outdoor", "wetland_edge", "indoor"}));
  localization_cmd->add_option("--config", lb.config, "Configuration file");
  localization_cmd->add_option("--set", lb.overrides,
                               "KEY=VALUE laid over the configuration (repeatable)");

  we::server::RegistrationBenchCli rb;
  auto* registration_cmd = bench_cmd->add_subcommand(
      "registration",
      "The paper's registration table: icp, global, global_icp, indoor and outdoor");
  registration_cmd->add_flag("--json", rb.json, "Print one JSON object instead of a table");
  registration_cmd->add_option("--setups", rb.setups, "Robot poses per environment (default 10)")
      ->check(CLI::Range(1, 100));
  registration_cmd->add_option("--runs", rb.runs, "Seeded frames per setup (default 10)")
      ->check(CLI::Range(1, 100));
  registration_cmd->add_option("--seed", rb.seed, "Seed of the setups and frames");
  registration_cmd->add_option("--config", rb.config, "Configuration file");

  we::server::FluxBenchCli xb;
  auto* flux_bench_cmd = bench_cmd->add_subcommand(
      "flux",
      "Closures on the twin's chamber through the flux analysis, graded against the "
      "undisturbed flux");
  flux_bench_cmd->add_option("--config", xb.config, "Configuration file");
  flux_bench_cmd->add_option("--profile", xb.profile,
                             "indoor, outdoor or wetland_edge (default outdoor)");
  flux_bench_cmd->add_option("--closures", xb.closures, "How many closures (default 200)")
      ->check(CLI::Range(1, 1000000));
  flux_bench_cmd->add_option("--seed", xb.seed, "Seed of the closures")
      ->check(CLI::NonNegativeNumber);
  flux_bench_cmd
      ->add_option("--closure-s", xb.closure_s,
                   "Closure time [s] (default: the config's sampling.closure_s)")
      ->check(CLI::PositiveNumber);
  flux_bench_cmd->add_option("--set", xb.overrides, "Override a config value: key.path=value");
  flux_bench_cmd->add_flag("--json", xb.json, "Print one JSON object");

  we::server::NavigationBenchCli nb;
  we::server::MissionBenchCli mb;
  auto* mission_bench_cmd = bench_cmd->add_subcommand(
      "mission", "Whole missions on many seeds, TCP placement graded against the true rings");
  mission_bench_cmd->add_option("--config", mb.config, "Configuration file");
  mission_bench_cmd->add_option("--site", mb.site, "Site file (default: the config's site_file)");
  mission_bench_cmd->add_option("--profile", mb.profile, "indoor or outdoor (default outdoor)");
  mission_bench_cmd->add_option("--missions", mb.missions, "How many missions (default 100)")
      ->check(CLI::Range(1, 100000));
  mission_bench_cmd->add_option("--seed", mb.seed, "Seed of the first mission (then +1 each)")
      ->check(CLI::NonNegativeNumber);
  mission_bench_cmd->add_option("--rings", mb.rings, "The site's first N rings (default all)")
      ->check(CLI::PositiveNumber);
  mission_bench_cmd->add_option("--closure-s", mb.closure_s, "Closure time [s] (default 60)")
      ->check(CLI::PositiveNumber);
  mission_bench_cmd->add_option("--set", mb.overrides, "Override a config value: key.path=value");
  mission_bench_cmd->add_flag("--json", mb.json, "Print one JSON object");
  we::server::FaultBenchCli fb;
  auto* fault_bench_cmd = bench_cmd->add_subcommand(
      "faults",
      "Each fault injected into a mission at each phase: what the robot did against its rule");
  fault_bench_cmd->add_option("--config", fb.config, "Configuration file");
  fault_bench_cmd->add_option("--site", fb.site, "Site file (default: the config's site_file)");
  fault_bench_cmd->add_option("--profile", fb.profile, "indoor or outdoor (default outdoor)");
  fault_bench_cmd->add_option("--seed", fb.seed, "Seed of every mission (default 1)")
      ->check(CLI::NonNegativeNumber);
  fault_bench_cmd->add_option("--rings", fb.rings, "The site's first N rings (default 6)")
      ->check(CLI::PositiveNumber);
  fault_bench_cmd->add_option("--closure-s", fb.closure_s, "Closure time [s] (default 60)")
      ->check(CLI::PositiveNumber);
  fault_bench_cmd->add_option("--duration-s", fb.duration_s, "Each fault in force [s] (default 30)")
      ->check(CLI::NonNegativeNumber);
  fault_bench_cmd->add_option("--kinds", fb.kinds, "Only these faults (comma separated)")
      ->delimiter(',');
  fault_bench_cmd->add_option("--phases", fb.phases, "Only these phases (comma separated)")
      ->delimiter(',');
  fault_bench_cmd->add_option("--set", fb.overrides, "Override a config value: key.path=value");
  fault_bench_cmd->add_flag("--json", fb.json, "Print one JSON object");
  auto* navigation_cmd = bench_cmd->add_subcommand("navigation",
                                                   "The paper's navigation table: seeded missions "
                                                   "on the ring grid, staging pose, TCP placement");
  navigation_cmd->add_flag("--json", nb.json, "Print one JSON object instead of a table");
  navigation_cmd->add_option("--missions", nb.missions, "Seeded missions (default 100)")
      ->check(CLI::Range(1, 10000));
  navigation_cmd->add_option("--seed", nb.seed, "Seed of the first mission");
  navigation_cmd->add_option("--profile", nb.profile, "outdoor (default) or indoor")
      ->check(CLI::IsMember({"outdoor", "indoor"}));
  navigation_cmd->add_option("--site", nb.site,
                             "Site file (default: the config's, the paper's grid)");
  navigation_cmd->add_option("--config", nb.config, "Configuration file");

  we::server::FluxCli fc;
  auto* flux_cmd = cli.add_subcommand(
      "flux", "Chamber fluxes (linear and exponential models) from LI-COR or CSV files");
  flux_cmd
      ->add_option("files", fc.files,
                   "LI-7810/LI-7820 .data, LI-8200 .json, or CSV time_s,conc[,h2o_ppm]")
      ->required();
  flux_cmd->add_option("--start", fc.start_iso,
                       "Closure start, ISO-8601 (UTC unless an offset is given)");
  flux_cmd->add_option("--duration", fc.duration_s, "Closure length [s]");
  flux_cmd->add_option("--aux", fc.aux,
                       "goFlux aux table: UniqueID, start.time, Area, Vtot, Tcham, Pcham");
  flux_cmd->add_option("--area-cm2", fc.area_cm2, "Collar area [cm2]");
  flux_cmd->add_option("--volume-l", fc.volume_l, "Total chamber volume [L]");
  flux_cmd->add_option("--dead-band", fc.dead_band_s,
                       "Dead band after closure [s] (default 20, or the file's)");
  flux_cmd->add_option("--crop-end", fc.crop_end_s, "Seconds dropped before opening");
  flux_cmd->add_option("--pressure-kpa", fc.pressure_kpa,
                       "Chamber pressure [kPa] (default 101.325)");
  flux_cmd->add_option("--temperature-c", fc.temperature_c, "Chamber temperature [C] (default 15)");
  flux_cmd->add_option("--gas", fc.gas, "CSV input: co2, ch4 or n2o");
  flux_cmd->add_option("--units", fc.units, "CSV input: ppm or ppb");
  flux_cmd->add_option("--hm", fc.hm,
                       "Exponential flux: goflux (slope at the dead band's end, default) or licor "
                       "(at t0, where the curve crosses the measured C0)");
  flux_cmd->add_option("--clock", fc.clock,
                       ".data files: whole-second (goFlux's, both window ends counted; default) "
                       "or exact (SECONDS + NANOSECONDS)");
  flux_cmd->add_option("--volume", fc.volume,
                       "Smart Chamber .json: total (the file's TotalVolume, which LI-COR's footer "
                       "uses; default) or goflux (ChamVolume or 4244.1 cm3, plus Area x Offset)");
  flux_cmd->add_flag("--keep-steps", fc.keep_steps,
                     "Flag steps (CH4 ebullition) but fit the series as it is (goFlux does)");
  flux_cmd->add_flag("--no-kappa-cap", fc.no_kappa_cap,
                     "Do not bound kappa by kappa_max (LI-COR's fit)");
  flux_cmd->add_flag("--wet", fc.wet, "Concentrations are wet: correct them to dry with H2O first");
  auto* fj = flux_cmd->add_flag("--json", fc.json, "Print JSON");
  flux_cmd->add_flag("--csv", fc.csv, "Print CSV")->excludes(fj);

  auto* gnss_cmd = cli.add_subcommand("gnss", "GNSS receiver tools");
  gnss_cmd->require_subcommand(1);
  std::string gnss_file;
  std::string gnss_format = "jsonl";
  auto* decode_cmd = gnss_cmd->add_subcommand(
      "decode", "Decode a u-blox UBX / NMEA capture, one record per message");
  decode_cmd->add_option("file", gnss_file, "Capture file")->required();
  decode_cmd->add_option("--format", gnss_format, "jsonl (default) or csv");

  we::server::SimulateCli sc;
  auto* simulate_cmd = cli.add_subcommand(
      "simulate", "Drive a scripted route in the digital twin, as fast as possible (lockstep)");
  simulate_cmd->add_option("--config", sc.config,
                           "Configuration file (default: config/wetexplorer.yaml)");
  simulate_cmd->add_option("--site", sc.site, "Site file (default: the config's site_file)");
  simulate_cmd->add_option("--profile", sc.profile,
                           "Noise profile: indoor, outdoor or a .yaml file (sim.profile)");
  simulate_cmd->add_option("--seed", sc.seed, "Seed of every random draw (sim.seed)")
      ->check(CLI::NonNegativeNumber);
  simulate_cmd->add_option("--route", sc.route, "loop7m (default) or grid5m");
  simulate_cmd->add_option("--duration", sc.duration_s, "Simulated seconds (default 60)")
      ->check(CLI::PositiveNumber);
  simulate_cmd->add_option("--set", sc.overrides, "Override a config value: key.path=value");
  simulate_cmd->add_flag("--json", sc.json, "Print one JSON object");
  simulate_cmd->add_option("--frames", sc.frames_dir,
                           "Poll every camera at the end and write RGB and depth PNGs here");
  we::server::MissionCli mc;
  auto* mission_cmd = simulate_cmd->add_subcommand(
      "mission", "Run one mission (navigate, align, sample every ring, return) on the twin");
  mission_cmd->add_option("--config", mc.config,
                          "Configuration file (default: config/wetexplorer.yaml)");
  mission_cmd->add_option("--site", mc.site, "Site file (default: the config's site_file)");
  mission_cmd->add_option("--profile", mc.profile, "Noise profile: indoor or outdoor");
  mission_cmd->add_option("--seed", mc.seed, "Seed of every random draw (sim.seed)")
      ->check(CLI::NonNegativeNumber);
  mission_cmd->add_option("--rings", mc.rings, "Sample the site's first N rings (default: all)")
      ->check(CLI::PositiveNumber);
  mission_cmd->add_option("--closure-s", mc.closure_s, "Closure time [s] (default: the config's)")
      ->check(CLI::PositiveNumber);
  mission_cmd->add_option("--retries", mc.retries, "Attempts per ring after the first (default 1)")
      ->check(CLI::Range(0, 10));
  mission_cmd->add_flag("--no-return", mc.no_return, "Stay at the last ring");
  mission_cmd->add_option("--order", mc.order, "Ring names in visit order (instead of --rings)")
      ->delimiter(',');
  mission_cmd->add_flag("--optimise-order", mc.optimise_order,
                        "Let the robot order the rings by planned path cost (Hybrid-A*)");
  mission_cmd->add_option("--db", mc.db,
                          "Store the whole run (mission, visits, samples, fluxes, events, poses)");
  mission_cmd->add_option("--faults", mc.faults,
                          "Inject the faults of this file (a faults: list) and grade each");
  mission_cmd->add_option("--set", mc.overrides, "Override a config value: key.path=value");
  mission_cmd->add_flag("--json", mc.json, "Print one JSON object");

  we::server::ExportCli ec;
  auto* export_cmd = cli.add_subcommand(
      "export", "Export samples, fluxes, rings or whole runs from the database (streamed)");
  export_cmd->add_option("--db", ec.db, "SQLite file")->required();
  export_cmd
      ->add_option("--format", ec.format,
                   "csv (raw concentrations, goFlux columns), fluxes-csv, geojson or json")
      ->required();
  export_cmd->add_option("--site", ec.site, "Only this site");
  export_cmd->add_option("--ring", ec.ring, "Only this ring");
  export_cmd->add_option("--run", ec.run, "Only this run (its id)")->check(CLI::NonNegativeNumber);
  export_cmd->add_option("--from", ec.from, "From this time (ISO 8601; UTC unless an offset)");
  export_cmd->add_option("--to", ec.to, "Up to this time, excluded (ISO 8601)");
  export_cmd->add_option("-o,--out", ec.out, "Output file, or - for stdout")->required();

  auto* db_cmd = cli.add_subcommand("db", "Database tools");
  db_cmd->require_subcommand(1);
  std::string db_file;
  std::string backup_out;
  auto* backup_cmd =
      db_cmd->add_subcommand("backup", "Online copy with SQLite's backup API (safe while running)");
  backup_cmd->add_option("--db", db_file, "SQLite file")->required();
  backup_cmd->add_option("-o,--out", backup_out, "The copy")->required();
  auto* migrate_cmd = db_cmd->add_subcommand("migrate", "Upgrade a database file in place");
  migrate_cmd->add_option("--db", db_file, "SQLite file")->required();

  we::server::UserCli uc;
  auto* user_cmd = cli.add_subcommand("user", "Users of the dashboard and the API (logins, roles)");
  user_cmd->require_subcommand(1);
  auto* user_add = user_cmd->add_subcommand("add", "Add a user; the password comes on stdin");
  auto* user_list = user_cmd->add_subcommand("list", "List users: name, role, created");
  auto* user_remove = user_cmd->add_subcommand("remove", "Remove a user and its tokens");
  auto* user_role = user_cmd->add_subcommand("set-role", "Change a user's role (ends its logins)");
  auto* user_passwd =
      user_cmd->add_subcommand("passwd", "Set a user's password from stdin (ends its logins)");
  for (auto* c : {user_add, user_list, user_remove, user_role, user_passwd}) {
    c->add_option("--db", uc.db, "SQLite file (created and migrated when needed)")->required();
    if (c != user_list) c->add_option("name", uc.name, "User name")->required();
  }
  user_add->add_option("--role", uc.role, "viewer, operator or admin")->required();
  user_role->add_option("role", uc.role, "viewer, operator or admin")->required();
  for (auto* c : {user_add, user_passwd})
    c->add_flag("--password-stdin", uc.password_stdin,
                "Read the password from the first line of standard input");

  auto* token_cmd = cli.add_subcommand("token", "Script tokens (Authorization: Bearer)");
  token_cmd->require_subcommand(1);
  auto* token_create =
      token_cmd->add_subcommand("create", "Make a token for a user; prints it and nothing else");
  auto* token_list = token_cmd->add_subcommand("list", "List tokens (never the tokens themselves)");
  auto* token_revoke = token_cmd->add_subcommand("revoke", "Revoke a token by its id");
  for (auto* c : {token_create, token_list, token_revoke})
    c->add_option("--db", uc.db, "SQLite file")->required();
  token_create->add_option("--user", uc.name, "Whose token (it has the user's role)")->required();
  token_create->add_option("--ttl-days", uc.ttl_days, "Days it works (default 90)");
  token_create->add_option("--label", uc.label, "What it is for");
  token_list->add_option("--user", uc.name, "Only this user's");
  token_revoke->add_option("id", uc.token_id, "Token id (token list)")->required();

  we::server::RegisterCli rc;
  auto* register_cmd = cli.add_subcommand(
      "register", "Register two point clouds (PCD or PLY): FPFH + RANSAC and/or ICP");
  register_cmd->add_option("--source", rc.source, "Source cloud (moved onto the target)")
      ->required();
  register_cmd->add_option("--target", rc.target, "Target cloud")->required();
  register_cmd->add_option("--method", rc.method, "icp, global or global_icp (default)");
  register_cmd->add_option("--voxel", rc.voxel_m,
                           "Downsampling leaf [cloud units]; default: target diagonal / 60");
  register_cmd->add_flag("--json", rc.json, "Print one JSON object");

  CLI11_PARSE(cli, argc, argv);
  // The offline commands print their results (JSON, tables) on stdout: their
  // log lines (the record writer's, the planner's) go to stderr. The server
  // keeps the default logger.
  if (!cli.get_subcommands().empty() && !*serve_cmd)
    spdlog::set_default_logger(spdlog::stderr_color_mt("wetexplorer"));
  if (*register_cmd) return we::server::run_register(rc);
  if (*user_cmd) {
    for (auto* c : {user_add, user_list, user_remove, user_role, user_passwd})
      if (*c) return we::server::run_user(c->get_name(), uc, std::cin);
  }
  if (*token_cmd) {
    for (auto* c : {token_create, token_list, token_revoke})
      if (*c) return we::server::run_token(c->get_name(), uc);
  }
  if (*export_cmd) return we::server::run_export(ec);
  if (*backup_cmd) return we::server::run_db_backup(db_file, backup_out);
  if (*migrate_cmd) return we::server::run_db_migrate(db_file);
  if (*mission_cmd) {
    if (mc.config.empty()) mc.config = we::server::find_default_config(exe_dir(argv[0])).string();
    return we::server::run_simulate_mission(mc);
  }
  if (*simulate_cmd) {
    if (sc.config.empty()) sc.config = we::server::find_default_config(exe_dir(argv[0])).string();
    return we::server::run_simulate(sc);
  }
  if (*flux_cmd) return we::server::run_flux(fc);
  if (*decode_cmd) return we::server::run_gnss_decode(gnss_file, gnss_format);
  if (*registration_cmd) {
    if (rb.config.empty()) rb.config = we::server::find_default_config(exe_dir(argv[0])).string();
    return we::server::run_registration_bench(rb);
  }
  if (*localization_cmd) {
    if (lb.config.empty()) lb.config = we::server::find_default_config(exe_dir(argv[0])).string();
    return we::server::run_localization_bench(lb);
  }
  if (*flux_bench_cmd) {
    if (xb.config.empty()) xb.config = we::server::find_default_config(exe_dir(argv[0])).string();
    return we::server::run_flux_bench(xb);
  }
  if (*mission_bench_cmd) {
    if (mb.config.empty()) mb.config = we::server::find_default_config(exe_dir(argv[0])).string();
    return we::server::run_mission_bench(mb);
  }
  if (*fault_bench_cmd) {
    if (fb.config.empty()) fb.config = we::server::find_default_config(exe_dir(argv[0])).string();
    return we::server::run_fault_bench(fb);
  }
  if (*navigation_cmd) {
    if (nb.config.empty()) nb.config = we::server::find_default_config(exe_dir(argv[0])).string();
    return we::server::run_navigation_bench(nb);
  }
  if (*planning_cmd) {
    if (pb.config.empty()) pb.config = we::server::find_default_config(exe_dir(argv[0])).string();
    return we::server::run_planning_bench(pb);
  }
  return serve(so, exe_dir(argv[0]));
}
