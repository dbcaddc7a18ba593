#include "cli/bench_commands.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "robot/bench/flux_benchmark.hpp"
#include "robot/bench/navigation_benchmark.hpp"
#include "robot/config/robot_config.hpp"
#include "robot/planning/ompl_planner.hpp"
#include "robot/planning/planning_benchmark.hpp"
#include "robot/runtime/localization_benchmark.hpp"
#include "robot/runtime/registration_benchmark.hpp"
#include "robot/sim/site_generator.hpp"
#include "server/app_config.hpp"

namespace we::server {

namespace {
nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
}  // namespace

int run_planning_bench(const PlanningBenchCli& cli) {
  std::vector<planning::BenchmarkMap> maps;
  planning::PlanningBenchmarkOptions opt;
  try {
    if (cli.config.empty()) throw std::runtime_error("no configuration file found; pass --config");
    const auto cfg = load_app_config(cli.config);
    opt.costmap = cfg.robot.planning.costmap;
    opt.footprint = cfg.robot.planning.footprint;
    opt.hybrid = cfg.robot.planning.hybrid;
    opt.smoother = cfg.robot.planning.smoother;
    maps.push_back({"grid_5m", config::load_site_file(cfg.robot.site_file), 1.5});
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer bench planning: " << e.what() << "\n";
    return 2;
  }
  sim::WetlandSpec spec;
  spec.seed = cli.seed;
  maps.push_back({"wetland_100m", sim::generate_wetland_site(spec), 3.0});
  opt.pairs = cli.pairs;
  opt.seed = cli.seed;
  opt.run_ompl = !cli.no_ompl;
  opt.ompl_fixed_budget_s = cli.ompl_fixed_budget_s;
  planning::set_ompl_seed(cli.seed);

  const auto rows = planning::run_planning_benchmark(
      maps, opt, [](const std::string& line) { std::cerr << "  " << line << std::endl; });

  if (cli.json) {
    nlohmann::json out{{"maps", nlohmann::json::array()}};
    for (const auto& m : rows) {
      nlohmann::json jm{{"name", m.name},
                        {"width_cells", m.width_cells},
                        {"height_cells", m.height_cells},
                        {"inflate_ms", m.inflate_ms},
                        {"planners", nlohmann::json::array()}};
      for (const auto& p : m.planners) {
        jm["planners"].push_back(
            {{"name", p.name},
             {"budget_s", p.budget_s},
             {"runs", p.runs},
             {"success", p.runs ? static_cast<double>(p.successes) / p.runs : 0.0},
             {"time_ms_median", number(p.time_ms_median)},
             {"time_ms_p95", number(p.time_ms_p95)},
             {"length_m_median", number(p.length_m_median)},
             {"cost_median", number(p.cost_median)},
             {"hybrid_cost_median_same_pairs", number(p.hybrid_cost_median_same_pairs)},
             {"min_clearance_m", number(p.min_clearance_m)}});
      }
      out["maps"].push_back(jm);
    }
    std::cout << out.dump(2) << std::endl;
    std::cerr << "hA*_same / hybrid_cost_median_same_pairs: Hybrid-A*'s median cost on the pairs "
                 "that planner solved"
              << std::endl;
    return 0;
  }
  for (const auto& m : rows) {
    std::printf("\n%s (%d x %d cells, inflation %.1f ms)\n", m.name.c_str(), m.width_cells,
                m.height_cells, m.inflate_ms);
    std::printf("%-28s %9s %8s %10s %10s %10s %10s %10s %11s\n", "planner", "budget_s", "success",
                "t_med_ms", "t_p95_ms", "len_med_m", "cost_med", "hA*_same", "min_clear_m");
    for (const auto& p : m.planners) {
      std::printf("%-28s %9.3f %7.0f%% %10.2f %10.2f %10.2f %10.2f %10.2f %11.3f\n", p.name.c_str(),
                  p.budget_s, p.runs ? 100.0 * p.successes / p.runs : 0.0, p.time_ms_median,
                  p.time_ms_p95, p.length_m_median, p.cost_median, p.hybrid_cost_median_same_pairs,
                  p.min_clearance_m);
    }
  }
  return 0;
}

int run_flux_bench(const FluxBenchCli& cli) {
  bench::FluxBenchmarkOptions opt;
  try {
    if (cli.config.empty()) throw std::runtime_error("no configuration file found; pass --config");
    std::vector<std::string> overrides{"sim.profile=" + cli.profile};
    overrides.insert(overrides.end(), cli.overrides.begin(), cli.overrides.end());
    const auto cfg = load_app_config(cli.config, overrides);
    opt.gas = cfg.robot.twin.gas;
    opt.chamber = cfg.robot.robot.sampling.chamber;
    opt.flux = cfg.robot.robot.sampling.flux;
    opt.closure_s = cli.closure_s > 0.0 ? cli.closure_s : cfg.robot.robot.sampling.closure_s;
    opt.seal_radius_m = cfg.robot.twin.seal_radius_m;
    opt.gimbal_compliance_rad = cfg.robot.twin.gimbal_compliance_rad;
    if (opt.closure_s <= opt.flux.dead_band_s + opt.flux.crop_end_s)
      throw std::runtime_error("--closure-s " + std::to_string(opt.closure_s) +
                               " is not longer than the dead band and crop");
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer bench flux: " << e.what() << "\n";
    return 2;
  }
  opt.closures = cli.closures;
  opt.seed = cli.seed;
  const auto r = bench::run_flux_benchmark(opt);
  const auto& eb = r.ebullition;
  if (cli.json) {
    nlohmann::json gases = nlohmann::json::object();
    for (const auto& row : r.rows) {
      gases[row.gas] = {{"closures", row.closures},
                        {"graded", row.graded},
                        {"best_median", number(row.best_median)},
                        {"best_p95_abs", number(row.best_p95_abs)},
                        {"within_10pct", number(row.within_10pct)},
                        {"hm_median", number(row.hm_median)},
                        {"lm_median", number(row.lm_median)},
                        {"config_temperature_median", number(row.config_t_median)},
                        {"config_temperature_p95_abs", number(row.config_t_p95_abs)},
                        {"steps_flagged", row.steps_flagged}};
    }
    nlohmann::json out{{"closures", opt.closures},
                       {"closure_s", opt.closure_s},
                       {"profile", cli.profile},
                       {"seed", opt.seed},
                       {"gases", gases},
                       {"ebullition",
                        {{"events", eb.events},
                         {"detectable", eb.detectable},
                         {"detected", eb.detected},
                         {"false_rises", eb.false_rises},
                         {"false_falls", eb.false_falls},
                         {"closures_with", eb.closures_with},
                         {"with_median", number(eb.with_median)},
                         {"with_p95_abs", number(eb.with_p95_abs)},
                         {"closures_outside", eb.closures_outside},
                         {"outside_median", number(eb.outside_median)},
                         {"outside_max_abs", number(eb.outside_max_abs)},
                         {"without_median", number(eb.without_median)}}},
                       {"ms_per_closure", r.ms_per_closure}};
    std::cout << out.dump(2) << std::endl;
    return 0;
  }
  std::printf("%d closures of %.0f s (%s profile), graded where the true flux is above 10x MDF\n",
              opt.closures, opt.closure_s, cli.profile.c_str());
  std::printf("%-4s %7s %10s %10s %9s %9s %9s %12s %12s %6s\n", "gas", "graded", "best_med",
              "best_p95|", "within10", "hm_med", "lm_med", "config_T_med", "config_T_p95", "steps");
  for (const auto& row : r.rows) {
    std::printf("%-4s %3d/%-3d %+9.2f%% %9.2f%% %8.0f%% %+8.2f%% %+8.2f%% %+11.2f%% %11.2f%% %6d\n",
                row.gas.c_str(), row.graded, row.closures, 100 * row.best_median,
                100 * row.best_p95_abs, 100 * row.within_10pct, 100 * row.hm_median,
                100 * row.lm_median, 100 * row.config_t_median, 100 * row.config_t_p95_abs,
                row.steps_flagged);
  }
  std::printf(
      "CH4 bubbles: %d into closed chambers (%d closures), %d in the detectable span, "
      "%d found; %d false rises, %d false falls\n",
      eb.events, eb.closures_with, eb.detectable, eb.detected, eb.false_rises, eb.false_falls);
  std::printf(
      "CH4 best flux: without a bubble %+.2f%%; with bubbles all in the span %+.2f%% "
      "(p95 |%.2f%%|); %d closures with a bubble outside it %+.2f%% (max |%.1f%%|)\n",
      100 * eb.without_median, 100 * eb.with_median, 100 * eb.with_p95_abs, eb.closures_outside,
      100 * eb.outside_median, 100 * eb.outside_max_abs);
  std::printf("%.1f ms per closure (twin and analysis)\n", r.ms_per_closure);
  return 0;
}

int run_localization_bench(const LocalizationBenchCli& cli) {
  runtime::LocalizationBenchmarkOptions opt;
  try {
    if (cli.config.empty()) throw std::runtime_error("no configuration file found; pass --config");
    // The paper's table is from the fen: the outdoor profile unless --profile
    // says otherwise, whatever the config's.
    std::vector<std::string> overrides{"sim.profile=" + cli.profile};
    overrides.insert(overrides.end(), cli.overrides.begin(), cli.overrides.end());
    const auto cfg = load_app_config(cli.config, overrides);
    opt.twin = cfg.robot.twin;
    opt.kinematics = cfg.robot.robot.kinematics;
    opt.localization = cfg.robot.robot.localization;
    opt.site = config::load_site_file(cfg.robot.site_file);
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer bench localization: " << e.what() << "\n";
    return 2;
  }
  opt.runs = cli.runs;
  opt.seed = cli.seed;
  opt.duration_s = cli.duration_s;
  opt.route = cli.route;
  const auto r = runtime::run_localization_benchmark(opt);
  if (cli.json) {
    nlohmann::json out{{"rows", nlohmann::json::array()},
                       {"ukf_update_us", r.ukf_update_us},
                       {"runs", opt.runs},
                       {"route", opt.route},
                       {"profile", cli.profile},
                       {"duration_s", opt.duration_s},
                       {"distance_m", r.distance_m},
                       {"gnss_rejected", r.gnss_rejected},
                       {"tilt_err_deg", number(r.tilt_err_deg)},
                       {"rtk_fix_err_m", number(r.rtk_fix_err_m)},
                       {"rtk_time_fraction",
                        {{"fixed", r.rtk_time_fraction.fixed},
                         {"float", r.rtk_time_fraction.rtk_float},
                         {"none", r.rtk_time_fraction.none},
                         {"epochs", r.rtk_time_fraction.epochs}}},
                       {"nees",
                        {{"mean", number(r.nees.mean)},
                         {"dof", r.nees.dof},
                         {"lower", number(r.nees.lower)},
                         {"upper", number(r.nees.upper)},
                         {"samples", r.nees.samples}}}};
    for (const auto& row : r.rows) {
      out["rows"].push_back({{"method", row.method},
                             {"pos_err_m", number(row.pos_err_m)},
                             {"pos_std_m", number(row.pos_std_m)},
                             {"pos_err_vs_rtk_m", number(row.pos_err_vs_rtk_m)},
                             {"head_err_deg", number(row.head_err_deg)},
                             {"head_std_deg", number(row.head_std_deg)},
                             {"samples", row.samples}});
    }
    std::cout << out.dump() << "\n";
    return 0;
  }
  std::printf("Localization in the twin, %s profile: %d runs of %s, %.0f s each, %.1f m driven\n",
              cli.profile.c_str(), opt.runs, opt.route.c_str(), opt.duration_s, r.distance_m);
  std::printf("%-14s %12s %12s %13s %14s %14s %8s\n", "method", "pos err [m]", "pos std [m]",
              "vs RTK [m]", "head err [deg]", "head std [deg]", "samples");
  for (const auto& row : r.rows) {
    std::printf("%-14s %12.4f %12.4f %13.4f %14.3f %14.3f %8zu\n", row.method.c_str(),
                row.pos_err_m, row.pos_std_m, row.pos_err_vs_rtk_m, row.head_err_deg,
                row.head_std_deg, row.samples);
  }
  std::printf("fused roll and pitch: %.3f deg from the true up (mean)\n", r.tilt_err_deg);
  std::printf("RTK-fixed readings: %.4f m from the true antenna (mean, 3D)\n", r.rtk_fix_err_m);
  std::printf("RTK epochs: %.1f %% fixed, %.1f %% float, %.1f %% no fix (%zu epochs)\n",
              100.0 * r.rtk_time_fraction.fixed, 100.0 * r.rtk_time_fraction.rtk_float,
              100.0 * r.rtk_time_fraction.none, r.rtk_time_fraction.epochs);
  std::printf(
      "position UKF NEES: mean %.2f (%d dof; 95 %% bounds of the mean %.2f-%.2f, %zu samples)\n",
      r.nees.mean, r.nees.dof, r.nees.lower, r.nees.upper, r.nees.samples);
  std::printf("position UKF: %.1f us per measurement (predict + update), %zu fixes rejected\n",
              r.ukf_update_us, r.gnss_rejected);
  return 0;
}

int run_registration_bench(const RegistrationBenchCli& cli) {
  runtime::RegistrationBenchmarkOptions opt;
  try {
    if (cli.config.empty()) throw std::runtime_error("no configuration file found; pass --config");
    for (const char* profile : {"indoor", "outdoor"}) {
      const auto cfg = load_app_config(cli.config, {std::string("sim.profile=") + profile});
      runtime::RegistrationBenchmarkOptions::Environment env{profile, cfg.robot.twin};
      // The target-view camera only.
      std::erase_if(env.twin.cameras, [](const auto& c) { return c.name != "target"; });
      if (env.twin.cameras.empty())
        throw std::runtime_error("robot.cameras has no 'target' camera");
      opt.environments.push_back(env);
      opt.pose = cfg.robot.robot.perception.pose;  // the configured perception parameters
    }
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer bench registration: " << e.what() << "\n";
    return 2;
  }
  opt.setups = cli.setups;
  opt.runs = cli.runs;
  opt.seed = cli.seed;
  const auto rows = runtime::run_registration_benchmark(opt);
  if (cli.json) {
    nlohmann::json out{
        {"rows", nlohmann::json::array()}, {"setups", opt.setups}, {"runs", opt.runs}};
    for (const auto& r : rows) {
      out["rows"].push_back({{"env", r.env},
                             {"method", r.method},
                             {"pos_err_mm", number(r.pos_err_mm)},
                             {"rot_err_deg", number(r.rot_err_deg)},
                             {"overlap", number(r.overlap)},
                             {"success", r.success},
                             {"truth_success", r.truth_success},
                             {"pos_err_all_mm", number(r.pos_err_all_mm)},
                             {"pos_err_common_mm", number(r.pos_err_common_mm)},
                             {"pos_err_map_mm", number(r.pos_err_map_mm)},
                             {"time_ms_median", number(r.time_ms_median)},
                             {"frames", r.frames}});
    }
    std::cout << out.dump() << "\n";
    return 0;
  }
  std::printf("Ring registration in the twin: %d setups x %d runs per environment\n", opt.setups,
              opt.runs);
  std::printf("%-8s %-11s %12s %13s %8s %9s %9s %10s %10s %10s %14s\n", "env", "method",
              "pos err [mm]", "axis err [deg]", "overlap", "success %", "truth %", "all [mm]",
              "common [mm]", "map [mm]", "time median ms");
  for (const auto& r : rows) {
    std::printf("%-8s %-11s %12.2f %13.2f %8.2f %9.0f %9.0f %10.2f %10.2f %10.2f %14.1f\n",
                r.env.c_str(), r.method.c_str(), r.pos_err_mm, r.rot_err_deg, r.overlap, r.success,
                r.truth_success, r.pos_err_all_mm, r.pos_err_common_mm, r.pos_err_map_mm,
                r.time_ms_median);
  }
  std::printf(
      "pos/axis err: over the frames each method registered (its own verdict); truth %%: "
      "a pose within %.0f mm and %.0f deg of the truth; all: every frame with a pose "
      "(fallbacks too); common: the frames all methods registered; map: through the "
      "calibrated camera mount; time: frames that reached registration\n",
      opt.truth_pos_mm, opt.truth_rot_deg);
  return 0;
}

int run_navigation_bench(const NavigationBenchCli& cli) {
  bench::NavigationBenchmarkOptions opt;
  try {
    if (cli.config.empty()) throw std::runtime_error("no configuration file found; pass --config");
    const auto cfg = load_app_config(cli.config, {"sim.profile=" + cli.profile});
    opt.robot = cfg.robot.robot;
    opt.twin = cfg.robot.twin;
    opt.site = config::load_site_file(cli.site.empty() ? cfg.robot.site_file
                                                       : std::filesystem::path(cli.site));
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer bench navigation: " << e.what() << "\n";
    return 2;
  }
  if (opt.site.rings.empty()) {
    std::cerr << "wetexplorer bench navigation: the site has no rings\n";
    return 2;
  }
  opt.profile = cli.profile;
  opt.missions = cli.missions;
  opt.seed = cli.seed;
  if (isatty(STDERR_FILENO)) {
    opt.progress = [](int done, int total) {
      std::fprintf(stderr, "\r  mission %d/%d", done, total);
      if (done == total) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
  }
  const auto r = bench::run_navigation_benchmark(opt);
  if (cli.json) {
    nlohmann::json missions = nlohmann::json::array();
    for (const auto& m : r.missions) {
      missions.push_back(
          {{"ring", m.ring},
           {"start", {{"x_m", m.start.x}, {"y_m", m.start.y}, {"yaw_rad", m.start.yaw}}},
           {"outcome", m.outcome},
           {"targeting", m.targeting},
           {"message", m.message},
           {"straight_distance_m", m.straight_distance_m},
           {"path_length_m", m.path_length_m},
           {"staging_time_s",
            m.staging_time_s >= 0.0 ? nlohmann::json(m.staging_time_s) : nlohmann::json(nullptr)},
           {"tcp_error_mm",
            m.tcp_error_mm >= 0.0 ? nlohmann::json(m.tcp_error_mm) : nlohmann::json(nullptr)},
           {"tcp_truth_error_mm", m.tcp_truth_error_mm >= 0.0 ? nlohmann::json(m.tcp_truth_error_mm)
                                                              : nlohmann::json(nullptr)},
           {"sealed", m.sealed},
           {"collisions", m.collisions},
           {"no_go_entries", m.no_go_entries},
           {"replans", m.replans}});
    }
    nlohmann::json out{{"profile", cli.profile},
                       {"missions", r.missions_run},
                       {"seed", cli.seed},
                       {"obstacle_avoidance_success", number(r.obstacle_avoidance_success)},
                       {"collisions", r.collisions},
                       {"no_go_entries", r.no_go_entries},
                       {"reached", number(r.reached)},
                       {"time_to_staging_s_mean", number(r.time_to_staging_s_mean)},
                       {"time_to_staging_s_sigma", number(r.time_to_staging_s_sigma)},
                       {"straight_distance_m_mean", number(r.straight_distance_m_mean)},
                       {"path_length_m_mean", number(r.path_length_m_mean)},
                       {"tcp_error_mm_mean", number(r.tcp_error_mm_mean)},
                       {"tcp_error_mm_sigma", number(r.tcp_error_mm_sigma)},
                       {"tcp_truth_error_mm_mean", number(r.tcp_truth_error_mm_mean)},
                       {"tcp_truth_error_mm_sigma", number(r.tcp_truth_error_mm_sigma)},
                       {"tcp_truth_error_mm_max", number(r.tcp_truth_error_mm_max)},
                       {"within_70mm", number(r.within_70mm)},
                       {"sealed", number(r.sealed)},
                       {"replans", r.replans},
                       {"sim_seconds", r.sim_s},
                       {"wall_seconds", r.wall_s},
                       {"per_mission", missions}};
    std::cout << out.dump() << "\n";
    return 0;
  }
  const bool indoor = cli.profile == "indoor";
  std::printf("Navigation in the twin, %s profile: %d seeded missions on site '%s' (seed %llu)\n",
              cli.profile.c_str(), r.missions_run, opt.site.name.c_str(),
              static_cast<unsigned long long>(cli.seed));
  std::printf("%-34s %14s %14s\n", "metric", "twin", indoor ? "paper (indoor)" : "paper (outdoor)");
  std::printf("%-34s %13.1f%% %13.1f%%\n", "obstacle avoidance success",
              100.0 * r.obstacle_avoidance_success, indoor ? 91.7 : 100.0);
  std::printf("%-34s %14.1f %14.1f\n", "time to staging pose, mean [s]", r.time_to_staging_s_mean,
              indoor ? 14.2 : 18.6);
  std::printf("%-34s %14.2f %14.2f\n", "TCP vs commanded target, mean [mm]", r.tcp_error_mm_mean,
              indoor ? 5.51 : 12.67);
  std::printf("%-34s %14.2f %14.2f\n", "TCP vs commanded target, sigma [mm]", r.tcp_error_mm_sigma,
              indoor ? 2.40 : 4.11);
  std::printf("%-34s %14.2f %14s\n", "TCP vs true ring, mean [mm]", r.tcp_truth_error_mm_mean, "-");
  std::printf("%-34s %14.2f %14s\n", "TCP vs true ring, sigma [mm]", r.tcp_truth_error_mm_sigma,
              "-");
  std::printf("%-34s %13.1f%% %14s\n", "within 70 mm (of all missions)", 100.0 * r.within_70mm,
              "-");
  std::printf("%-34s %14d %14s\n", "collisions / no-go entries", r.collisions + r.no_go_entries,
              "-");
  std::printf("%-34s %14d %14s\n", "replans", r.replans, "-");
  std::printf(
      "to the staging pose: %.2f m straight, %.2f m planned, on average; %.0f s simulated in %.1f "
      "s\n",
      r.straight_distance_m_mean, r.path_length_m_mean, r.sim_s, r.wall_s);
  return 0;
}

}  // namespace we::server
