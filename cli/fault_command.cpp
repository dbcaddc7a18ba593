#include "cli/fault_command.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <iterator>

#include "cli/mission_db.hpp"
#include "cli/mission_setup.hpp"

namespace we::server {

nlohmann::json fault_json(const bench::FaultOutcome& f) {
  nlohmann::json j{{"kind", sim::to_string(f.spec.kind)},
                   {"phase", f.spec.phase},
                   {"occurrence", f.spec.occurrence},
                   {"at_s", f.spec.at_s},
                   {"duration_s", f.spec.duration_s},
                   {"rule", bench::to_string(f.rule)},
                   {"injected", f.injected},
                   {"met", f.met},
                   {"why", f.why}};
  if (!f.injected) return j;
  j.update({{"start_s", f.start_s},
            {"end_s", f.end_s >= 0.0 ? nlohmann::json(f.end_s) : nullptr},
            {"state_at_start", f.state_at_start},
            {"states", f.states},
            {"driven_blind_m", f.driven_blind_m},
            {"contacts", f.contacts},
            {"motors_zero_at_end", f.motors_zero_at_end},
            {"chamber_up_at_end", f.chamber_up_at_end},
            {"run_status", f.run_status},
            {"rings_done", f.rings_done},
            {"rings", f.rings},
            {"visits", f.visits},
            {"records_lost", f.records},
            {"did", fault_did(f)}});
  return j;
}

std::string fault_did(const bench::FaultOutcome& f) {
  if (!f.injected) return f.why;
  std::string s;
  for (const auto& st : f.states) s += (s.empty() ? "" : " > ") + st;
  s += "; " + f.run_status + ", " + std::to_string(f.rings_done) + " of " +
       std::to_string(f.rings) + " rings sampled";
  for (const auto& v : f.visits)
    if (v.rfind(" done") == std::string::npos || v.find('(') != std::string::npos) s += "; " + v;
  return s;
}

namespace {

// Where in a six-ring mission each phase is hit: the second ring's legs
// (the first ring's are often short), the start, the way back. at_s into the
// phase, so the fault lands inside it.
struct PhasePoint {
  const char* phase;
  int occurrence;
  double at_s;
};
constexpr PhasePoint kPhasePoints[] = {{"positioning", 1, 0.0},
                                       {"navigating", 2, 3.0},
                                       {"targeting", 2, 1.0},
                                       {"sampling", 2, 20.0},
                                       {"returning", 1, 3.0}};

}  // namespace

int run_fault_bench(const FaultBenchCli& cli) {
  std::vector<sim::FaultKind> kinds;
  for (const auto& k : cli.kinds) {
    const auto kind = sim::fault_kind_from_string(k);
    if (!kind) {
      std::cerr << "wetexplorer bench faults: --kinds: unknown fault '" << k
                << "' (expected gnss_outage, rtk_float, imu_freeze, slip_patch, lift_stall, "
                   "analyzer_silent, camera_blackout, disk_full)\n";
      return 2;
    }
    kinds.push_back(*kind);
  }
  if (kinds.empty()) kinds.assign(std::begin(sim::kAllFaultKinds), std::end(sim::kAllFaultKinds));
  std::vector<PhasePoint> points;
  for (const auto& p : kPhasePoints)
    if (cli.phases.empty() ||
        std::find(cli.phases.begin(), cli.phases.end(), p.phase) != cli.phases.end())
      points.push_back(p);
  if (points.empty()) {
    std::cerr << "wetexplorer bench faults: --phases: none of positioning, navigating, targeting, "
                 "sampling, returning given\n";
    return 2;
  }
  nlohmann::json rows = nlohmann::json::array();
  int met = 0, injected = 0, lost = 0;
  if (!cli.json) {
    std::printf("| fault | phase | rule | what the robot did | rule held |\n");
    std::printf("|---|---|---|---|---|\n");
  }
  for (const auto kind : kinds) {
    for (const auto& point : points) {
      AppConfig cfg;
      auto setup = mission_setup("bench faults", cli.config, cli.site, cli.profile, cli.seed,
                                 cli.overrides, cli.rings, cfg);
      if (!setup) return 2;
      auto& opt = *setup;
      opt.spec.closure_s = cli.closure_s;
      opt.spec.dead_band_s =
          std::min(cfg.robot.robot.sampling.flux.dead_band_s, 0.5 * cli.closure_s);
      sim::FaultSpec f;
      f.kind = kind;
      f.phase = point.phase;
      f.occurrence = point.occurrence;
      f.at_s = point.at_s;
      f.duration_s = cli.duration_s;
      if (auto errors = f.validate(); !errors.empty()) {
        std::cerr << "wetexplorer bench faults: " << errors.front() << "\n";
        return 2;
      }
      opt.faults = {f};
      TempDbFile file;
      MissionDb database(file.path, opt.site, cfg.database.writer);
      attach(database, opt);
      const auto res = bench::run_mission_simulation(opt);
      const auto& o = res.faults.front();
      injected += o.injected ? 1 : 0;
      met += o.injected && o.met ? 1 : 0;
      lost += o.records.empty() ? 0 : 1;
      auto row = fault_json(o);
      row["sim_seconds"] = res.sim_seconds;
      row["wall_seconds"] = res.wall_seconds;
      rows.push_back(row);
      if (!cli.json) {
        std::printf("| %s | %s #%d +%.0f s | %s | %s | %s |\n", sim::to_string(kind), point.phase,
                    point.occurrence, point.at_s, bench::to_string(o.rule), fault_did(o).c_str(),
                    !o.injected ? "n/a"
                    : o.met     ? "yes"
                                : ("**no**: " + o.why).c_str());
        std::fflush(stdout);
      }
    }
  }
  if (cli.json) {
    std::cout << nlohmann::json{{"profile", cli.profile},
                                {"seed", cli.seed},
                                {"rings", cli.rings},
                                {"closure_s", cli.closure_s},
                                {"duration_s", cli.duration_s},
                                {"injected", injected},
                                {"met", met},
                                {"runs_with_records_lost", lost},
                                {"faults", rows}}
                     .dump()
              << "\n";
  } else {
    std::printf("\n%d faults injected, %d met their rule (%.0f %%), %d runs lost records\n",
                injected, met, injected > 0 ? 100.0 * met / injected : 0.0, lost);
  }
  return met == injected ? 0 : 1;
}

}  // namespace we::server
