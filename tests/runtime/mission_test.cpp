// Whole missions on the twin, through the robot's real command interface:
// graded against the twin's truth and against what reached the database.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "db/database.hpp"
#include "db/migrations.hpp"
#include "db/record_writer.hpp"
#include "db/site_repository.hpp"
#include "tests/db/scalar_query.hpp"
#include "tests/runtime/nav_rig.hpp"
#include "tests/test_paths.hpp"

namespace we::runtime {
namespace {

using db::test_util::count;
using std::chrono::milliseconds;
using std::chrono::seconds;

mission::MissionSpec spec_of(std::vector<std::string> rings, double closure_s) {
  mission::MissionSpec s;
  s.rings = std::move(rings);
  s.closure_s = closure_s;
  return s;
}

bool final_state(const std::string& s) {
  return s == "completed" || s == "aborted" || s == "failed";
}

/// Runs until the mission ends (or `limit_s` passes) and returns its telemetry.
MissionTelemetry run_mission(NavRig& rig, double limit_s) {
  for (double t = 0.0; t < limit_s; t += 0.2) {
    rig.robot->run_for(milliseconds(200));
    if (final_state(rig.handle().telemetry().mission.state)) break;
  }
  return rig.handle().telemetry().mission;
}

/// Runs until `pred` holds on the telemetry (or `limit_s` passes).
bool run_until(NavRig& rig, double limit_s, const std::function<bool(const Telemetry&)>& pred) {
  for (double t = 0.0; t < limit_s; t += 0.1) {
    if (pred(rig.handle().telemetry())) return true;
    rig.robot->run_for(milliseconds(100));
  }
  return pred(rig.handle().telemetry());
}

struct Db {
  test::TempDir dir;
  std::filesystem::path path = dir.path() / "mission.db";
  std::unique_ptr<db::RecordWriter> writer;
  explicit Db(const site::Site& site) {
    db::Database d(path);
    db::migrate(d);
    db::SiteRepository(d).upsert(site);
    writer = std::make_unique<db::RecordWriter>(path, db::WriterParams{});
  }
  double real(const std::string& sql) const {
    db::Database d(path);
    auto st = d.prepare(sql);
    st.step();
    return st.column_double(0);
  }
};

site::Site demo_site() {
  return config::load_site_file(test::source_dir() / "config" / "sites" / "demo.yaml");
}

// DESIGN.md section 6 end to end on the outdoor profile: positioning on
// RTK, two rings each reached, aligned by perception, sealed and sampled
// for five minutes, the way back, and every row in the database.
TEST(Mission, TwoRingsOutdoorsAreSampledAndTheWholeRunIsStored) {
  Db db(demo_site());
  NavRig rig("outdoor", 2, {}, {}, db.writer.get());
  ASSERT_TRUE(rig.handle().post(StartMission{spec_of({"R1", "R2"}, 300.0)}).accepted);
  const auto m = run_mission(rig, 1800.0);
  ASSERT_EQ(m.state, "completed") << m.message;
  // The last word is the return's (the receiver may have lost its fix on
  // the way, as this seed's does: then it waited for RTK and went on).
  EXPECT_NE(m.message.find("back at the start"), std::string::npos) << m.message;
  EXPECT_TRUE(rig.sink.saw("mission", "2 of 2 rings sampled")) << m.message;
  const auto& g = rig.twin->ground_truth();
  EXPECT_EQ(g.collisions, 0);
  EXPECT_EQ(g.no_go_entries, 0);
  EXPECT_FALSE(g.chamber_resting);
  // Back where it started, within the navigator's goal tolerance.
  EXPECT_LT(
      std::hypot(g.T_map_base.x - rig.site.start_pose.x, g.T_map_base.y - rig.site.start_pose.y),
      0.3);
  ASSERT_EQ(m.rings.size(), 2u);
  for (const auto& r : m.rings) {
    EXPECT_EQ(r.status, "done") << r.ring << ": " << r.fault;
    EXPECT_TRUE(r.sealed) << r.ring;
    EXPECT_EQ(r.attempts, 1) << r.ring;
    EXPECT_EQ(r.targeting, "registered") << r.ring;
    EXPECT_GT(r.staging_time_s, 0.0) << r.ring;
    const auto& ring = rig.ring(r.ring);
    std::printf("  %s: CO2 %.3f (true %.3f), CH4 %.3f (true %.3f), N2O %.3f (true %.3f)\n",
                r.ring.c_str(), r.co2_flux, ring.sim_flux_co2, r.ch4_flux, ring.sim_flux_ch4,
                r.n2o_flux, ring.sim_flux_n2o);
    EXPECT_NEAR(r.co2_flux / ring.sim_flux_co2, 1.0, 0.10) << r.ring;
  }

  ASSERT_TRUE(db.writer->flush());
  EXPECT_EQ(db.writer->stats().dropped(), 0u);
  const auto& p = db.path;
  EXPECT_EQ(count(p, "SELECT count(*) FROM runs"), 1);
  EXPECT_EQ(count(p,
                  "SELECT count(*) FROM runs WHERE status = 'completed' AND site = 'demo' "
                  "AND ended_utc IS NOT NULL AND run_key = '" +
                      m.run_key + "'"),
            1);
  EXPECT_EQ(count(p,
                  "SELECT count(*) FROM ring_visits WHERE status = 'done' AND attempt = 1 "
                  "AND targeting = 'registered' AND staging_time_s > 0 AND sealed = 1 "
                  "AND tcp_error_m < 0.02 AND chamber_area_m2 > 0 AND ended_utc IS NOT NULL"),
            2);
  EXPECT_GE(count(p, "SELECT count(*) FROM gas_samples"), 2 * 2 * 280);  // two analyzers at 1 Hz
  EXPECT_EQ(count(p, "SELECT count(*) FROM fluxes"), 2 * 3 * 2);         // rings x gases x models
  // Every best flux well above its detection limit is near the truth. Not
  // the 5 %: goFlux reads the exponential model's slope at the end
  // of the 20 s dead band, the twin's truth is the undisturbed flux at
  // closure, and the twin's sealed chamber saturates at kappa = 0.002 /s,
  // so the method sits exp(-0.04) = 3.9 % low by definition; with the
  // analyzers' noise the six-ring runs of three seeds spread from -8.6 %
  // to +3.3 % (README, Missions). 10 % still catches a wrong chamber, a
  // wrong visit or a unit slip.
  db::Database d(p);
  auto st = d.prepare(
      "SELECT r.name, f.gas, f.flux, f.mdf FROM fluxes f JOIN ring_visits v ON f.visit_id = v.id "
      "JOIN rings r ON v.ring_id = r.id WHERE f.best = 1");
  int graded = 0;
  while (st.step()) {
    const auto& ring = rig.ring(st.column_text(0));
    const std::string gas = st.column_text(1);
    const double truth = gas == "co2"   ? ring.sim_flux_co2
                         : gas == "ch4" ? ring.sim_flux_ch4
                                        : ring.sim_flux_n2o;
    if (!(std::abs(truth) > 10.0 * st.column_double(3))) continue;
    ++graded;
    EXPECT_NEAR(st.column_double(2) / truth, 1.0, 0.10) << ring.name << " " << gas;
  }
  EXPECT_GE(graded, 2);
  EXPECT_GE(count(p, "SELECT count(*) FROM events WHERE kind = 'mission'"), 9);
  // Leaving R1 and R2 after their closures, it backed out before turning:
  // the indoor six-ring run swept a chassis corner over R6's collar when it
  // turned on the spot where the (odometry-only) map estimate had drifted.
  EXPECT_GE(count(p,
                  "SELECT count(*) FROM events WHERE message LIKE "
                  "'%the chamber was over a collar; backing out%'"),
            2);
  EXPECT_GT(count(p, "SELECT count(*) FROM poses"), 100);
}

// Abort in the middle of a closure: the chamber goes up, the robot stands,
// and every sample taken so far is kept with its visit marked failed.
TEST(Mission, AbortMidClosureRaisesTheChamberAndKeepsTheSamples) {
  Db db(demo_site());
  NavRig rig("outdoor", 3, {}, {}, db.writer.get());
  ASSERT_TRUE(rig.handle().post(StartMission{spec_of({"R1", "R2"}, 300.0)}).accepted);
  ASSERT_TRUE(run_until(rig, 300.0, [](const Telemetry& t) { return t.closure_elapsed_s > 60.0; }));
  ASSERT_TRUE(rig.twin->ground_truth().chamber_sealed);
  ASSERT_TRUE(rig.handle().post(AbortMission{}).accepted);
  rig.robot->run_for(milliseconds(200));
  EXPECT_EQ(rig.handle().telemetry().mission.state, "aborted");
  ASSERT_TRUE(
      run_until(rig, 60.0, [](const Telemetry& t) { return t.lift_state == "home_locked"; }));
  EXPECT_EQ(rig.handle().telemetry().mode, RobotMode::kIdle);
  rig.robot->run_for(seconds(5));
  EXPECT_LT(rig.twin->ground_truth().twist.vx, 1e-3);
  ASSERT_TRUE(db.writer->flush());
  const auto& p = db.path;
  EXPECT_EQ(count(p, "SELECT count(*) FROM runs WHERE status = 'aborted'"), 1);
  EXPECT_EQ(count(p,
                  "SELECT count(*) FROM ring_visits r JOIN rings g ON r.ring_id = g.id "
                  "WHERE g.name = 'R1' AND r.status = 'failed'"),
            1);
  EXPECT_EQ(count(p,
                  "SELECT count(*) FROM ring_visits r JOIN rings g ON r.ring_id = g.id "
                  "WHERE g.name = 'R2' AND r.status = 'skipped'"),
            1);
  EXPECT_GE(count(p, "SELECT count(*) FROM gas_samples"), 2 * 55);
}

// The e-stop ends a mission in any state: motors zero at once, the run aborted.
class EStopInMissionState : public ::testing::TestWithParam<const char*> {};

TEST_P(EStopInMissionState, AbortsTheRunAndStopsTheRobot) {
  const std::string state = GetParam();
  // Positioning passes within a tick once RTK is fixed: an estimate that
  // never converges holds the run there.
  NavRig rig("outdoor", 4, {}, [&](config::RobotConfig& c) {
    if (state == "positioning") c.robot.mission.max_position_sigma_m = 1e-6;
  });
  ASSERT_TRUE(rig.handle().post(StartMission{spec_of({"R1"}, 300.0)}).accepted);
  ASSERT_TRUE(run_until(rig, 300.0, [&](const Telemetry& t) { return t.mission.state == state; }))
      << "never " << state << ": " << rig.handle().telemetry().mission.message;
  rig.robot->run_for(milliseconds(500));
  ASSERT_TRUE(rig.handle().post(EStop{}).accepted);
  rig.robot->run_for(milliseconds(100));
  const auto t = rig.handle().telemetry();
  EXPECT_EQ(t.mode, RobotMode::kEStop);
  EXPECT_EQ(t.mission.state, "aborted");
  EXPECT_NE(t.mission.message.find("emergency stop"), std::string::npos) << t.mission.message;
  EXPECT_EQ(t.left_rpm_cmd, 0.0);
  EXPECT_EQ(t.right_rpm_cmd, 0.0);
  // A release does not bring the mission back.
  rig.handle().post(ReleaseEStop{});
  rig.robot->run_for(seconds(5));
  EXPECT_EQ(rig.handle().telemetry().mission.state, "aborted");
  EXPECT_EQ(rig.handle().telemetry().mode, RobotMode::kIdle);
}

INSTANTIATE_TEST_SUITE_P(States, EStopInMissionState,
                         ::testing::Values("positioning", "navigating", "targeting", "sampling"));

// A ring behind an obstacle that leaves no way to its staging poses: the
// recovery tries again, then the ring is recorded as skipped and the
// mission goes on with the next one.
TEST(Mission, ARingHiddenByAnObstacleIsRetriedThenSkipped) {
  NavRig rig("indoor", 5, {}, [](config::RobotConfig& c) { c.robot.mission.require_rtk = false; });
  // A disc over R6 that the chamber's final approach cannot clear.
  ASSERT_TRUE(rig.handle().post(AddObstacle{rig.ring("R6").p_map, 0.8}).accepted);
  rig.robot->run_for(seconds(1));  // the costmap is rebuilt on the planning worker
  ASSERT_TRUE(rig.handle().post(StartMission{spec_of({"R6", "R5"}, 60.0)}).accepted);
  const auto m = run_mission(rig, 1200.0);
  ASSERT_EQ(m.rings.size(), 2u);
  EXPECT_EQ(m.rings[0].status, "skipped") << m.rings[0].fault;
  EXPECT_EQ(m.rings[0].attempts, 2);
  EXPECT_NE(m.rings[0].fault.find("navigation"), std::string::npos) << m.rings[0].fault;
  EXPECT_EQ(m.rings[1].status, "done") << m.rings[1].fault;
  EXPECT_EQ(m.state, "completed") << m.message;
  EXPECT_EQ(rig.twin->ground_truth().collisions, 0);
  EXPECT_TRUE(rig.sink.saw("mission", "recovery at R6"));
}

// Below the battery threshold while driving: the rest is skipped and the
// robot drives home. The twin draws about 10.5 A while driving (6.5 A idle
// plus 20 A per m/s), so 0.15 % of 35 Ah go about 16 s into the 27 s drive
// to R2.
TEST(Mission, LowBatteryMidMissionGoesHome) {
  NavRig rig("outdoor", 6, {}, [](config::RobotConfig& c) {
    c.twin.initial_state_of_charge = 0.5;
    c.robot.mission.low_battery_fraction = 0.4985;
    // The check before the start believes a battery far larger than the
    // twin's, so the mission starts and the twin's runs low on the way.
    c.robot.mission.battery_capacity_wh = 1e6;
  });
  ASSERT_TRUE(rig.handle().post(StartMission{spec_of({"R2", "R1"}, 300.0)}).accepted);
  const auto m = run_mission(rig, 900.0);
  EXPECT_EQ(m.state, "completed") << m.message;
  EXPECT_NE(m.message.find("battery"), std::string::npos) << m.message;
  for (const auto& r : m.rings) EXPECT_EQ(r.status, "skipped") << r.ring;
  EXPECT_TRUE(rig.sink.saw("mission", "going home"));
  const auto& g = rig.twin->ground_truth();
  EXPECT_GT(g.distance_m, 3.0) << "it had driven part of the way before turning back";
  EXPECT_LT(
      std::hypot(g.T_map_base.x - rig.site.start_pose.x, g.T_map_base.y - rig.site.start_pose.y),
      0.3);
}

// While a mission owns the robot, nothing else may move it; pausing lets
// the operator drive, and resume takes over again.
TEST(Mission, OtherMotionIsRefusedUntilPausedAndResumeGoesOn) {
  NavRig rig("outdoor", 7);
  const auto h = rig.handle();
  ASSERT_TRUE(h.post(StartMission{spec_of({"R2"}, 300.0)}).accepted);
  ASSERT_TRUE(
      run_until(rig, 120.0, [](const Telemetry& t) { return t.mission.state == "navigating"; }));
  h.post(SetDemo{true});
  h.post(NavigateTo{"R1", std::nullopt, true});
  h.post(Sample{});
  rig.robot->run_for(milliseconds(200));
  EXPECT_TRUE(rig.sink.saw("command", "demo refused: mission"));
  EXPECT_TRUE(rig.sink.saw("command", "navigate refused: mission"));
  EXPECT_TRUE(rig.sink.saw("command", "sample refused: mission"));
  EXPECT_EQ(h.telemetry().navigation.ring, "R2");
  ASSERT_TRUE(h.post(StartMission{spec_of({"R1"}, 300.0)}).accepted);
  rig.robot->run_for(milliseconds(200));
  EXPECT_TRUE(rig.sink.saw("mission", "mission refused: a mission is running"));
  // The refused start touched nothing: the running mission still drives.
  EXPECT_EQ(h.telemetry().mission.state, "navigating");
  EXPECT_NE(h.telemetry().navigation.phase, "idle");
  EXPECT_FALSE(rig.sink.saw("mode", "a mission started"));
  EXPECT_FALSE(rig.sink.saw("navigation", "a mission started"));

  h.post(PauseMission{});
  rig.robot->run_for(milliseconds(200));
  EXPECT_EQ(h.telemetry().mission.state, "paused");
  EXPECT_EQ(h.telemetry().mode, RobotMode::kIdle);
  ASSERT_TRUE(h.post(Teleop{{0.1, 0.0}}).accepted);
  rig.robot->run_for(milliseconds(100));
  EXPECT_EQ(h.telemetry().mode, RobotMode::kTeleop);
  h.post(ResumeMission{});
  const auto m = run_mission(rig, 900.0);
  EXPECT_EQ(m.state, "completed") << m.message;
  ASSERT_EQ(m.rings.size(), 1u);
  EXPECT_EQ(m.rings[0].status, "done") << m.rings[0].fault;
}

// Teach mode: parked with the chamber over R1, the operator records a ring.
// It is where the estimate puts the TCP (RTK fixed), and it is at once in
// the robot's site (a mission may name it), in the costmap (its collar is a
// no-go disc) and in the database with the fix it was taught on; loading
// the site file again keeps it.
TEST(Mission, TeachRecordsTheRingUnderTheChamberOnRtkFixed) {
  Db db(demo_site());
  NavRig rig(
      "outdoor", 9,
      [](site::Site& s) {
        s.start_pose = {-0.60, 0.0, 0.0};
      },
      {}, db.writer.get());
  rig.robot->run_for(seconds(30));
  ASSERT_TRUE(rig.handle().post(TeachRing{"T1", 0.05, 0.20}).accepted);
  rig.robot->run_for(seconds(1));
  ASSERT_TRUE(rig.sink.saw("teach", "ring T1 taught at")) << "no teach event";
  const auto& sites = rig.robot->site().rings;
  const auto it =
      std::find_if(sites.begin(), sites.end(), [](const auto& r) { return r.name == "T1"; });
  ASSERT_NE(it, sites.end());
  // The rig parks the TCP truly over R1: the taught position is off by
  // what the estimate is off.
  const geometry::Vec2 truth = rig.ring("R1").p_map;
  std::printf("taught T1 %.1f mm from the collar under the chamber\n",
              1e3 * (it->p_map - truth).norm());
  EXPECT_LT((it->p_map - truth).norm(), 0.03);
  EXPECT_TRUE(rig.handle().has_ring("T1"));
  // The handle's snapshot of the site (GET /api/v1/site) has it too.
  const auto snapshot = rig.handle().site();
  ASSERT_TRUE(snapshot);
  EXPECT_TRUE(std::any_of(snapshot->rings.begin(), snapshot->rings.end(),
                          [](const auto& r) { return r.name == "T1"; }));
  const auto map = rig.robot->costmap();
  int cx = 0, cy = 0;
  ASSERT_TRUE(map->world_to_cell(it->p_map.x(), it->p_map.y(), cx, cy));
  EXPECT_GE(map->cost(cx, cy), map->possibly_inscribed_cost())
      << "the collar is not in the costmap";
  ASSERT_TRUE(db.writer->flush());
  EXPECT_EQ(count(db.path,
                  "SELECT count(*) FROM rings WHERE name = 'T1' AND taught_carr_soln = 2 "
                  "AND taught_sigma_m > 0 AND taught_utc IS NOT NULL AND retired = 0"),
            1);
  {
    db::Database d(db.path);
    db::SiteRepository repo(d);
    repo.upsert(demo_site());  // what the server does at every start
    const auto loaded = repo.load("demo");
    ASSERT_TRUE(loaded);
    const auto t1 = std::find_if(loaded->rings.begin(), loaded->rings.end(),
                                 [](const auto& r) { return r.name == "T1"; });
    ASSERT_NE(t1, loaded->rings.end()) << "the site file's reload retired the taught ring";
    EXPECT_NEAR(t1->p_map.x(), it->p_map.x(), 1e-9);
  }
  // A mission may name it.
  EXPECT_TRUE(rig.handle().post(StartMission{spec_of({"T1"}, 300.0)}).accepted);
}

TEST(Mission, TeachIsRefusedOnRtkFloat) {
  NavRig rig(
      "outdoor", 9,
      [](site::Site& s) {
        s.start_pose = {-0.60, 0.0, 0.0};
      },
      [](config::RobotConfig& c) {
        c.twin.gnss.float_windows = {{0.0, 1e9}};
      });
  rig.robot->run_for(seconds(5));
  ASSERT_EQ(rig.handle().telemetry().gnss_carr_soln, 1);
  const auto rings = rig.robot->site().rings.size();
  ASSERT_TRUE(rig.handle().post(TeachRing{"T1", 0.05, 0.20}).accepted);
  rig.robot->run_for(seconds(1));
  EXPECT_TRUE(
      rig.sink.saw("teach", "ring T1 not taught: RTK is not fixed (carrier solution float"));
  EXPECT_EQ(rig.robot->site().rings.size(), rings);
  EXPECT_FALSE(rig.handle().has_ring("T1"));
}

// The battery check before a start: at 30 % (95 Wh above the 20 %
// threshold of a 945 Wh battery) the six rings (about 120 Wh) do not fit:
// the mission is cut to the rings that do, with an event; at 20.5 % not
// even one fits and it is refused.
TEST(Mission, ABatteryTooLowForTheWholeMissionShortensOrRefusesIt) {
  const mission::MissionSpec six = spec_of({"R1", "R2", "R3", "R4", "R5", "R6"}, 300.0);
  {
    NavRig rig("outdoor", 10, {},
               [](config::RobotConfig& c) { c.twin.initial_state_of_charge = 0.30; });
    ASSERT_TRUE(rig.handle().post(StartMission{six}).accepted);
    rig.robot->run_for(milliseconds(200));
    const auto m = rig.handle().telemetry().mission;
    EXPECT_NE(m.state, "idle");
    EXPECT_GE(m.rings.size(), 1u);
    EXPECT_LT(m.rings.size(), 6u);
    EXPECT_EQ(m.rings.front().ring, "R1");
    EXPECT_TRUE(rig.sink.saw("mission", "mission shortened to its first"));
    EXPECT_TRUE(rig.sink.saw("mission", "(planned paths)"));
  }
  {
    NavRig rig("outdoor", 10, {},
               [](config::RobotConfig& c) { c.twin.initial_state_of_charge = 0.205; });
    ASSERT_TRUE(rig.handle().post(StartMission{six}).accepted);
    rig.robot->run_for(milliseconds(200));
    EXPECT_EQ(rig.handle().telemetry().mission.state, "idle");
    EXPECT_TRUE(rig.sink.saw("mission", "not even the first ring fits"));
  }
}

// The battery check prices the tour by its planned paths, not straight
// lines: a ditch between the rows of rings (open only at the east end)
// makes R1 -> R4 -> home far longer than the straight lines times
// tour_path_factor. The charge covers the straight-line price with 10 % to
// spare: priced by straight lines the mission would start whole; priced by
// its plans it is shortened to R1.
TEST(Mission, TheBatteryCheckPricesTheTourByItsPlannedPaths) {
  auto ditch = [](site::Site& s) {
    std::erase_if(s.no_go_zones, [](const site::NoGoZone& z) { return z.name == "willow"; });
    std::erase_if(s.sim.obstacles, [](const site::Obstacle& o) { return o.name == "willow"; });
    s.no_go_zones.push_back(
        {"ditch", site::NoGoKind::kPond, {{-3.0, 2.3}, {5.8, 2.3}, {5.8, 2.7}, {-3.0, 2.7}}});
  };
  const mission::MissionSpec two = spec_of({"R1", "R4"}, 60.0);
  const mission::MissionParams mp;
  site::Site site = config::load_site_file(test::source_dir() / "config" / "sites" / "demo.yaml");
  ditch(site);
  const geometry::Vec2 start(site.start_pose.x, site.start_pose.y);
  const double straight_wh = mission::estimate_energy_wh(
      two, {site.find_ring("R1")->p_map, site.find_ring("R4")->p_map}, start, mp);
  const double soc = mp.low_battery_fraction + 1.1 * straight_wh / mp.battery_capacity_wh;
  NavRig rig("outdoor", 10, ditch,
             [soc](config::RobotConfig& c) { c.twin.initial_state_of_charge = soc; });
  ASSERT_TRUE(rig.handle().post(StartMission{two}).accepted);
  ASSERT_TRUE(run_until(rig, 30.0, [](const Telemetry& t) { return t.mission.state != "idle"; }));
  const auto m = rig.handle().telemetry().mission;
  ASSERT_EQ(m.rings.size(), 1u);
  EXPECT_EQ(m.rings.front().ring, "R1");
  EXPECT_TRUE(
      rig.sink.saw("mission", "pricing the tour of 2 rings by planned path cost (4 plans)"));
  EXPECT_TRUE(rig.sink.saw("mission", "mission shortened to its first 1 of 2 rings"));
  EXPECT_TRUE(rig.sink.saw("mission", "(planned paths)"));
  rig.handle().post(AbortMission{});
  rig.robot->run_for(milliseconds(200));
}

}  // namespace
}  // namespace we::runtime

namespace we::runtime {
namespace {

// "Optimise order": every leg planned with Hybrid-A* on the site costmap,
// the cheapest order visited. A zig-zag through the demo grid must lose.
TEST(Mission, OptimisedRingOrderBeatsAZigZagGivenOrderByPlannedPath) {
  NavRig rig("outdoor", 3);
  auto spec = spec_of({"R6", "R1", "R5", "R2", "R4", "R3"}, 300.0);
  spec.optimise_order = true;
  ASSERT_TRUE(rig.handle().post(StartMission{spec}).accepted);
  ASSERT_TRUE(
      run_until(rig, 60.0, [](const Telemetry& t) { return t.mission.state == "navigating"; }));
  double planned = -1.0, given = -1.0;
  for (const auto& e : rig.sink.events) {
    if (e.kind == "mission" && e.message.starts_with("ring order ")) {
      ASSERT_EQ(std::sscanf(e.message.c_str() + e.message.find("about"),
                            "about %lf m of planned travel (as given %lf m", &planned, &given),
                2)
          << e.message;
    }
  }
  ASSERT_GT(planned, 0.0) << "no ring order event";
  EXPECT_LT(planned, 0.8 * given) << "planned " << planned << " m, given " << given << " m";
  const auto m = rig.handle().telemetry().mission;
  std::vector<std::string> order;
  for (const auto& r : m.rings) order.push_back(r.ring);
  EXPECT_NE(order, spec.rings);
  auto sorted = order;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<std::string>{"R1", "R2", "R3", "R4", "R5", "R6"}));
  EXPECT_EQ(rig.handle().telemetry().navigation.ring, order.front());
  rig.handle().post(AbortMission{});
  rig.robot->run_for(std::chrono::milliseconds(200));
}

// An abort that arrives while the rings are being ordered: no mission starts.
TEST(Mission, AbortWhileOrderingStartsNothing) {
  NavRig rig("outdoor", 3);
  auto spec = spec_of({"R3", "R1", "R2"}, 300.0);
  spec.optimise_order = true;
  const auto h = rig.handle();
  ASSERT_TRUE(h.post(StartMission{spec}).accepted);
  ASSERT_TRUE(h.post(AbortMission{}).accepted);
  rig.robot->run_for(std::chrono::seconds(2));
  EXPECT_EQ(h.telemetry().mission.state, "idle");
  EXPECT_TRUE(rig.sink.saw("mission",
                           "mission not started: aborted by the operator while its "
                           "tour was being planned"));
  EXPECT_FALSE(rig.sink.saw("mission", "ring order "));
}

}  // namespace
}  // namespace we::runtime

namespace we::runtime {
namespace {

// Keeps every visit record the robot hands to storage.
struct VisitLog : RecordSink {
  bool offer(Record r) noexcept override {
    if (const auto* v = std::get_if<VisitRecord>(&r)) visits.push_back(*v);
    return true;
  }
  std::vector<VisitRecord> visits;
};

// Quality control on the twin: a reed stem under the rim (the twin's
// injected leak) lets outside air in; the robot sees CO2 not rising,
// lowers the chamber again and samples once more; both closures are stored.
TEST(Mission, ALeakingClosureOnTheTwinIsReseatedAndSampledAgain) {
  VisitLog log;
  NavRig rig("outdoor", 1, {}, {}, &log);
  rig.twin->leak_next_seatings(1);
  ASSERT_TRUE(rig.handle().post(StartMission{spec_of({"R1"}, 300.0)}).accepted);
  const auto m = run_mission(rig, 1800.0);
  ASSERT_EQ(m.state, "completed") << m.message;
  ASSERT_EQ(m.rings.size(), 1u);
  EXPECT_TRUE(m.rings[0].reseated);
  EXPECT_EQ(m.rings[0].status, "done");
  EXPECT_TRUE(rig.sink.saw("mission", "re-seating the chamber at R1 (quality: CO2 not rising"));
  // The flux of the second (sealed) five-minute closure is the twin's,
  // within the 10 % the mission targets grade by.
  EXPECT_NEAR(m.rings[0].co2_flux, rig.ring("R1").sim_flux_co2,
              0.1 * std::abs(rig.ring("R1").sim_flux_co2));
  // Two closures, two visit rows: the first ends failed with why, the second done.
  std::map<std::string, VisitRecord> last;
  for (const auto& v : log.visits)
    if (v.final) last[v.visit_key] = v;
  ASSERT_EQ(last.size(), 2u);
  const auto& first = last.begin()->second;    // "<run>-R1"
  const auto& second = last.rbegin()->second;  // "<run>-R1-reseat"
  EXPECT_EQ(second.visit_key, first.visit_key + "-reseat");
  EXPECT_EQ(first.status, "failed");
  EXPECT_NE(first.message.find("re-seated and sampled again"), std::string::npos) << first.message;
  EXPECT_EQ(second.status, "done");
}

}  // namespace
}  // namespace we::runtime

namespace we::runtime {
namespace {

// A collar set since the survey: the world has R1, the robot's site does
// not. Taught (RTK fixed, chamber over it), it is a ring perception names
// when the camera sees it, without a restart.
TEST(Mission, ARingTaughtSinceTheStartIsOneThatPerceptionRecognises) {
  NavRig rig(
      "outdoor", 9,
      [](site::Site& s) {
        s.start_pose = {-0.60, 0.0, 0.0};
      },
      {}, nullptr,
      [](site::Site& robot_site) {
        std::erase_if(robot_site.rings, [](const site::Ring& r) { return r.name == "R1"; });
      });
  const auto h = rig.handle();
  rig.robot->run_for(std::chrono::seconds(30));
  ASSERT_TRUE(h.post(TeachRing{"N1", 0.05, 0.20}).accepted);
  rig.robot->run_for(std::chrono::seconds(1));
  ASSERT_TRUE(rig.sink.saw("teach", "ring N1 taught at")) << "no teach event";
  // Back up to where the target camera sees the collar (a staging distance).
  for (int i = 0; i < 45; ++i) {
    h.post(Teleop{{-0.10, 0.0}});
    rig.robot->run_for(std::chrono::milliseconds(100));
  }
  rig.robot->run_for(std::chrono::seconds(3));
  const auto t = h.telemetry();
  ASSERT_TRUE(t.perception_detected) << "the camera does not see the collar from here";
  EXPECT_EQ(t.perception_ring, "N1");
  EXPECT_LT(t.perception_survey_offset_m, 0.05);
}

}  // namespace
}  // namespace we::runtime
