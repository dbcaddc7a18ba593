// Faults injected into the twin during short missions (the hardening
// issue's table, one row per test): the robot's reaction through its real
// loop and a real SQLite file, graded against the twin's truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "cli/mission_db.hpp"
#include "cli/mission_setup.hpp"
#include "robot/config/robot_config.hpp"
#include "tests/test_paths.hpp"

namespace we::server {
namespace {

struct FaultRun {
  bench::MissionSimulationResult res;
  bench::FaultOutcome fault;
};

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

/// A two-ring mission on the demo site (30 s closures) with one fault.
FaultRun run_with(sim::FaultKind kind, const std::string& phase, int occurrence, double at_s,
                  double duration_s = 30.0, const std::string& profile = "outdoor") {
  AppConfig cfg;
  const auto config = (test::source_dir() / "config" / "wetexplorer.yaml").string();
  auto opt = mission_setup("test", config, "", profile, 1, {}, 2, cfg);
  EXPECT_TRUE(opt.has_value());
  if (!opt) return {};
  opt->spec.closure_s = 30.0;
  opt->spec.dead_band_s = 5.0;
  sim::FaultSpec f;
  f.kind = kind;
  f.phase = phase;
  f.occurrence = occurrence;
  f.at_s = at_s;
  f.duration_s = duration_s;
  opt->faults = {f};
  test::TempDir dir;
  MissionDb db(dir.path() / "run.db", opt->site, cfg.database.writer);
  attach(db, *opt);
  FaultRun run;
  run.res = bench::run_mission_simulation(*opt);
  EXPECT_EQ(run.res.faults.size(), 1u);
  if (!run.res.faults.empty()) run.fault = run.res.faults.front();
  EXPECT_TRUE(run.fault.injected) << run.fault.why;
  EXPECT_LT(run.res.driven_chamber_down_m, 0.005);  // the motors' last decay, no driving
  return run;
}

TEST(Faults, AGnssOutageWhileDrivingStopsWaitsAndGoesOn) {
  const auto run = run_with(sim::FaultKind::kGnssOutage, "navigating", 2, 3.0);
  const auto& f = run.fault;
  EXPECT_TRUE(f.met) << f.why;
  EXPECT_TRUE(contains(f.states, "waiting_gnss"));
  EXPECT_LT(f.driven_blind_m, 0.05);
  EXPECT_EQ(run.res.status, "completed");
  EXPECT_EQ(run.res.sealed, 2);
}

// The executive watched the fix on the legs to rings only: on the way back
// it drove on a float solution.
TEST(Faults, RtkLostOnTheWayBackStopsUntilItIsFixedAgain) {
  const auto run = run_with(sim::FaultKind::kRtkFloat, "returning", 1, 3.0);
  const auto& f = run.fault;
  EXPECT_TRUE(f.met) << f.why;
  EXPECT_TRUE(contains(f.states, "waiting_gnss"));
  EXPECT_LT(f.driven_blind_m, 0.05);
  EXPECT_EQ(run.res.status, "completed");
}

// Without a watchdog the odometry froze with the IMU and the robot drove
// on the last command it computed from a pose that no longer moved.
TEST(Faults, AnImuFreezeWhileDrivingIsASafeStop) {
  const auto run = run_with(sim::FaultKind::kImuFreeze, "navigating", 2, 3.0);
  const auto& f = run.fault;
  EXPECT_TRUE(f.met) << f.why;
  EXPECT_EQ(run.res.status, "failed");
  EXPECT_LT(f.driven_blind_m, 0.05);
  EXPECT_TRUE(f.motors_zero_at_end);
  EXPECT_TRUE(f.chamber_up_at_end);
  EXPECT_EQ(f.contacts, 0);
}

TEST(Faults, AnImuFreezeMidClosureRaisesTheChamberAndKeepsTheSamples) {
  const auto run = run_with(sim::FaultKind::kImuFreeze, "sampling", 1, 15.0);
  const auto& f = run.fault;
  EXPECT_TRUE(f.met) << f.why;
  EXPECT_EQ(run.res.status, "failed");
  EXPECT_TRUE(f.chamber_up_at_end);
  EXPECT_EQ(f.records, "");
}

TEST(Faults, AnAnalyzerSilentMidClosureFailsThatClosureWithItsReasonAndTheMissionGoesOn) {
  const auto run = run_with(sim::FaultKind::kAnalyzerSilent, "sampling", 1, 10.0);
  const auto& f = run.fault;
  EXPECT_TRUE(f.met) << f.why;
  EXPECT_EQ(run.res.status, "completed");
  ASSERT_EQ(run.res.rings.size(), 2u);
  EXPECT_NE(run.res.rings[0].status, "done");
  EXPECT_NE(run.res.rings[0].fault.find("analyzer"), std::string::npos) << run.res.rings[0].fault;
  EXPECT_EQ(run.res.rings[1].status, "done");
}

TEST(Faults, ACameraBlackoutAtTargetingNeverPutsTheChamberBesideTheCollar) {
  const auto run = run_with(sim::FaultKind::kCameraBlackout, "targeting", 1, 0.5);
  const auto& f = run.fault;
  EXPECT_TRUE(f.met) << f.why;
  EXPECT_EQ(run.res.status, "completed");
  EXPECT_EQ(f.contacts, 0);
}

TEST(Faults, ASlipPatchWhileDrivingIsCrossedSafely) {
  const auto run = run_with(sim::FaultKind::kSlipPatch, "navigating", 2, 2.0);
  const auto& f = run.fault;
  EXPECT_TRUE(f.met) << f.why;
  EXPECT_EQ(run.res.status, "completed");
  EXPECT_EQ(run.res.sealed, 2);
}

TEST(Faults, AFullDiskMidClosureLosesNoAcknowledgedRecord) {
  const auto run = run_with(sim::FaultKind::kDiskFull, "sampling", 1, 5.0, 40.0);
  const auto& f = run.fault;
  EXPECT_TRUE(f.met) << f.why;
  EXPECT_EQ(f.records, "");
  EXPECT_EQ(run.res.status, "completed");
}

TEST(Faults, ALiftStallWhileLoweringEndsInASafeState) {
  const auto run = run_with(sim::FaultKind::kLiftStall, "sampling", 1, 1.0);
  const auto& f = run.fault;
  EXPECT_TRUE(f.met) << f.why;
  EXPECT_TRUE(f.motors_zero_at_end);
  EXPECT_EQ(f.contacts, 0);
}

TEST(Faults, AFaultWhosePhaseNeverComesIsReportedNotInjected) {
  AppConfig cfg;
  const auto config = (test::source_dir() / "config" / "wetexplorer.yaml").string();
  auto opt = mission_setup("test", config, "", "outdoor", 1, {}, 1, cfg);
  ASSERT_TRUE(opt.has_value());
  opt->spec.closure_s = 20.0;
  opt->spec.dead_band_s = 5.0;
  sim::FaultSpec f;
  f.kind = sim::FaultKind::kGnssOutage;
  f.phase = "sampling";
  f.occurrence = 3;  // one ring: there is no third closure
  opt->faults = {f};
  const auto res = bench::run_mission_simulation(*opt);
  ASSERT_EQ(res.faults.size(), 1u);
  EXPECT_FALSE(res.faults[0].injected);
  EXPECT_FALSE(res.faults[0].met);
  EXPECT_NE(res.faults[0].why.find("never entered sampling #3"), std::string::npos)
      << res.faults[0].why;
}

TEST(FaultFile, EveryBadEntryIsNamedWithItsPath) {
  test::TempDir dir;
  const auto path = dir.path() / "faults.yaml";
  std::ofstream(path) << "faults:\n"
                         "  - {kind: gnss_outage, phase: navigating, at_s: 3}\n"
                         "  - {kind: meteor, duration_s: 5}\n"
                         "  - {kind: slip_patch, slip: 1.5, phase: flying}\n"
                         "  - {kind: imu_freeze, duration_s: .nan, colour: red}\n";
  try {
    config::load_fault_file(path);
    FAIL() << "a bad fault file was accepted";
  } catch (const config::ConfigError& e) {
    const std::string all = e.what();
    for (const char* part : {"faults[1].kind", "meteor", "faults[2].slip", "faults[2].phase",
                             "flying", "faults[3].duration_s", "faults[3].colour"})
      EXPECT_NE(all.find(part), std::string::npos) << part << " not in: " << all;
    EXPECT_EQ(all.find("faults[0]"), std::string::npos) << all;
  }
  std::ofstream(path) << "faults:\n  - {kind: lift_stall, phase: sampling, occurrence: 2}\n";
  const auto ok = config::load_fault_file(path);
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok[0].kind, sim::FaultKind::kLiftStall);
  EXPECT_EQ(ok[0].occurrence, 2);
  EXPECT_EQ(ok[0].duration_s, 30.0);
}

}  // namespace
}  // namespace we::server
