#include "robot/runtime/robot.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "db/database.hpp"
#include "db/dataset_export.hpp"
#include "db/migrations.hpp"
#include "db/record_writer.hpp"
#include "db/site_repository.hpp"
#include "robot/config/robot_config.hpp"
#include "robot/sim/twin.hpp"
#include "tests/test_paths.hpp"

namespace we::runtime {
namespace {

using std::chrono::seconds;

class CountingSink : public RecordSink {
 public:
  bool offer(Record r) noexcept override {
    if (std::holds_alternative<PoseRecord>(r)) ++poses;
    if (const auto* e = std::get_if<EventRecord>(&r)) events.push_back(e->event);
    if (const auto* f = std::get_if<FluxRecord>(&r)) fluxes.push_back(*f);
    if (std::holds_alternative<GasSampleRecord>(r)) ++gas_samples;
    if (const auto* v = std::get_if<VisitRecord>(&r)) visits.push_back(*v);
    if (next != nullptr) next->offer(std::move(r));
    return true;
  }
  SinkHealth health() const noexcept override { return health_report; }
  SinkHealth health_report;  // what the test says storage reports
  int poses = 0;
  int gas_samples = 0;
  std::vector<Event> events;
  std::vector<FluxRecord> fluxes;
  std::vector<VisitRecord> visits;
  RecordSink* next = nullptr;  // optionally pass records on (to the database)
};

struct Rig {
  explicit Rig(std::uint64_t seed = 1, RecordSink* next = nullptr, sim::TwinParams tp = {}) {
    sink.next = next;
    site = config::load_site_file(test::source_dir() / "config" / "sites" / "demo.yaml");
    params.executor = {time::ExecutorMode::kLockstep, 1.0};
    params.frames = {
        {"base_link", "tcp", geometry::make_isometry(geometry::Vec3(0.60, 0.0, 0.30), {})}};
    params.sampling.chamber = {0.0318, 0.004244, 101325.0, 288.15};  // as the twin's chamber
    params.demo_on_start = false;
    tp.seed = seed;
    auto t = std::make_unique<sim::Twin>(tp, params.kinematics, site.start_pose, site);
    twin = t.get();
    robot = std::make_unique<Robot>(params, site, std::move(t), clock, &sink);
  }
  site::Site site;
  RobotParams params;
  time::SimClock clock;
  CountingSink sink;
  sim::Twin* twin = nullptr;  // owned by robot; ground truth for the test only
  std::unique_ptr<Robot> robot;
};

TEST(Robot, DrivesTheDemoRouteAndItsOdometryTracksTheTwin) {
  Rig rig;
  rig.robot->handle().post(SetDemo{true});
  rig.robot->run_for(seconds(120));
  const auto t = rig.robot->handle().telemetry();
  const auto& truth = rig.twin->ground_truth();
  EXPECT_EQ(t.mode, RobotMode::kDemo);
  EXPECT_GT(truth.distance_m, 25.0);  // about 0.3 m/s with turns
  // Flat ground, no slip: encoder odometry stays within centimetres.
  EXPECT_NEAR(t.p_map_base.x(), truth.T_map_base.x, 0.05);
  EXPECT_NEAR(t.p_map_base.y(), truth.T_map_base.y, 0.05);
  EXPECT_GE(t.demo_laps, 1u);
  // Telemetry at 20 Hz, poses logged at 5 Hz.
  EXPECT_NEAR(static_cast<double>(t.seq), 20.0 * 120, 2.0);
  EXPECT_NEAR(rig.sink.poses, 5 * 120, 1);
}

TEST(Robot, OnSlippingBumpyGroundThePositionUkfKeepsItsEstimateOnTheTwin) {
  // The outdoor profile's ground: encoder odometry alone would be metres off
  // after a lap; the fused estimate stays within a few centimetres.
  sim::TwinParams tp;
  tp.terrain.bump_amplitude_m = 0.10;
  tp.slip = {1.25, 0.03, 0.01, 0.05, 0.03};
  Rig rig(3, nullptr, tp);
  rig.robot->handle().post(SetDemo{true});
  double worst = 0.0;
  for (int i = 0; i < 240; ++i) {
    rig.robot->run_for(std::chrono::milliseconds(500));
    if (i < 10) continue;  // the first fixes settle the height
    const auto p = rig.robot->handle().telemetry().p_map_base;
    const auto& truth = rig.twin->ground_truth().T_map_base;
    worst = std::max(worst, std::hypot(p.x() - truth.x, p.y() - truth.y));
  }
  const auto t = rig.robot->handle().telemetry();
  EXPECT_TRUE(t.localization_gnss_ok);
  EXPECT_LT(worst, 0.08);
  EXPECT_GT(rig.twin->ground_truth().distance_m, 25.0);
  EXPECT_EQ(rig.twin->ground_truth().no_go_entries, 0);
  EXPECT_EQ(rig.twin->ground_truth().collisions, 0);
}

// Kidnapped: the robot is carried 3 m while parked, and nothing it senses
// but RTK says so. Every fix then fails the gate of an estimate that is
// sure of itself; after reinit_after_s the estimate restarts from RTK and
// says so in an event.
TEST(Robot, AKidnappedRobotRestartsItsEstimateFromRtk) {
  Rig rig;
  rig.robot->run_for(seconds(5));
  auto pose = rig.twin->ground_truth().T_map_base;
  pose.x += 3.0;
  rig.twin->teleport(pose);
  rig.robot->run_for(seconds(10));
  EXPECT_GT(std::abs(rig.robot->handle().telemetry().p_map_base.x() - pose.x), 2.0);
  rig.robot->run_for(seconds(8));  // reinit_after_s is 15 s
  const auto t = rig.robot->handle().telemetry();
  EXPECT_NEAR(t.p_map_base.x(), pose.x, 0.05);
  EXPECT_NEAR(t.p_map_base.y(), pose.y, 0.05);
  int restarts = 0;
  for (const auto& e : rig.sink.events)
    restarts +=
        e.kind == "localization" && e.message.find("restarted from RTK") != std::string::npos;
  EXPECT_EQ(restarts, 1);
}

TEST(Robot, StaysInsideTheSiteAndOutOfNoGoZonesOnTheDemoRoute) {
  Rig rig;
  rig.robot->handle().post(SetDemo{true});
  for (int i = 0; i < 300; ++i) {
    rig.robot->run_for(std::chrono::milliseconds(500));
    const auto& p = rig.twin->ground_truth().T_map_base;
    for (const auto& z : rig.site.no_go_zones) {
      const bool inside = geometry::contains(z.polygon, {p.x, p.y});
      if (z.kind == site::NoGoKind::kBoundary) {
        ASSERT_TRUE(inside) << "left the site at " << p.x << ", " << p.y;
      } else {
        ASSERT_FALSE(inside) << "entered " << z.name << " at " << p.x << ", " << p.y;
      }
    }
  }
}

TEST(Robot, EStopZeroesTheMotorsUntilReleased) {
  Rig rig;
  const auto h = rig.robot->handle();
  h.post(SetDemo{true});
  rig.robot->run_for(seconds(5));
  ASSERT_GT(std::abs(rig.twin->ground_truth().twist.vx), 0.1);
  EXPECT_TRUE(h.post(EStop{}).accepted);
  rig.robot->run_for(seconds(2));
  EXPECT_EQ(h.telemetry().mode, RobotMode::kEStop);
  EXPECT_NEAR(rig.twin->ground_truth().twist.vx, 0.0, 1e-3);
  // Demo is refused while latched.
  h.post(SetDemo{true});
  rig.robot->run_for(seconds(2));
  EXPECT_EQ(h.telemetry().mode, RobotMode::kEStop);
  EXPECT_NEAR(rig.twin->ground_truth().twist.vx, 0.0, 1e-3);
  h.post(ReleaseEStop{});
  h.post(SetDemo{true});
  rig.robot->run_for(seconds(3));
  EXPECT_EQ(h.telemetry().mode, RobotMode::kDemo);
  EXPECT_GT(std::abs(rig.twin->ground_truth().twist.vx), 0.05);
  bool saw_estop_event = false;
  for (const auto& e : rig.sink.events)
    saw_estop_event |= e.message.find("emergency stop") != std::string::npos;
  EXPECT_TRUE(saw_estop_event);
}

TEST(Robot, TeleopStopsWhenTheDeadManTimesOut) {
  Rig rig;
  const auto h = rig.robot->handle();
  h.post(SetDemo{false});
  rig.robot->run_for(seconds(2));  // the lift homes and locks first: no driving before
  h.post(Teleop{{0.4, 0.0}});
  rig.robot->run_for(std::chrono::milliseconds(400));
  EXPECT_EQ(h.telemetry().mode, RobotMode::kTeleop);
  EXPECT_GT(rig.twin->ground_truth().twist.vx, 0.2);
  rig.robot->run_for(seconds(2));  // no fresh twist: dead-man fires
  EXPECT_EQ(h.telemetry().mode, RobotMode::kIdle);
  EXPECT_NEAR(rig.twin->ground_truth().twist.vx, 0.0, 1e-3);
  EXPECT_FALSE(h.post(Teleop{{5.0, 0.0}}).accepted);
  EXPECT_FALSE(h.post(Teleop{{NAN, 0.0}}).accepted);
}

// The IMU's samples drive the odometry: without them the pose stands still
// while the tracks move. The watchdog stops the robot, refuses motion while
// the IMU is silent and lets it drive again when samples come back.
TEST(Robot, AnImuThatFallsSilentStopsTheRobotAndMotionIsRefusedUntilItSpeaksAgain) {
  Rig rig;
  const auto h = rig.robot->handle();
  rig.robot->run_for(seconds(2));  // the lift homes and locks
  auto drive = [&](double s) {
    for (double t = 0.0; t < s; t += 0.1) {
      h.post(Teleop{{0.4, 0.0}});
      rig.robot->run_for(std::chrono::milliseconds(100));
    }
  };
  drive(1.0);
  ASSERT_EQ(h.telemetry().mode, RobotMode::kTeleop);
  ASSERT_GT(rig.twin->ground_truth().twist.vx, 0.2);
  rig.twin->faults().imu_silent = true;
  drive(1.0);  // the operator keeps pushing the stick
  EXPECT_EQ(h.telemetry().mode, RobotMode::kIdle);
  EXPECT_NEAR(rig.twin->ground_truth().twist.vx, 0.0, 0.03);  // braked from 0.4, settling
  const double x_stopped = rig.twin->ground_truth().T_map_base.x;
  drive(2.0);
  EXPECT_NEAR(rig.twin->ground_truth().T_map_base.x, x_stopped, 0.005) << "teleop drove blind";
  NavigateTo to_ring;
  to_ring.ring = rig.site.rings.front().name;
  h.post(to_ring);
  rig.robot->run_for(std::chrono::milliseconds(200));
  auto has_event = [&](const std::string& kind, const std::string& part) {
    return std::any_of(rig.sink.events.begin(), rig.sink.events.end(), [&](const Event& e) {
      return e.kind == kind && e.message.find(part) != std::string::npos;
    });
  };
  EXPECT_TRUE(has_event("imu", "no IMU sample for"));
  EXPECT_TRUE(has_event("navigation", "the IMU sends no samples"));
  EXPECT_NE(h.telemetry().mode, RobotMode::kNavigating);
  rig.twin->faults().imu_silent = false;
  rig.robot->run_for(std::chrono::milliseconds(200));
  EXPECT_TRUE(has_event("imu", "IMU samples again"));
  drive(1.0);
  EXPECT_EQ(h.telemetry().mode, RobotMode::kTeleop);
  EXPECT_GT(rig.twin->ground_truth().twist.vx, 0.2);
}

TEST(Robot, SameSeedGivesTheSameRunAndAnotherSeedADifferentOne) {
  auto final_pose = [](std::uint64_t seed) {
    Rig rig(seed);
    rig.robot->handle().post(SetDemo{true});
    rig.robot->run_for(seconds(60));
    return rig.robot->handle().telemetry().p_map_base;
  };
  const auto a = final_pose(3);
  const auto b = final_pose(3);
  const auto c = final_pose(4);
  EXPECT_EQ(a, b);  // bit-identical
  EXPECT_NE(a, c);  // encoder noise differs
}

TEST(Robot, TelemetrySubscribersGetEverySnapshot) {
  Rig rig;
  std::atomic<int> n{0};
  double last_t = -1;
  bool increasing = true;
  const auto id = rig.robot->handle().subscribe_telemetry([&](const Telemetry& t) {
    increasing = increasing && t.sim_time_s > last_t;
    last_t = t.sim_time_s;
    ++n;
  });
  rig.robot->run_for(seconds(10));
  EXPECT_EQ(n, 200);
  EXPECT_TRUE(increasing);
  rig.robot->handle().unsubscribe(id);
  rig.robot->run_for(seconds(1));
  EXPECT_EQ(n, 200);
}

TEST(Robot, WaitsForTheLiftBeforeDriving) {
  Rig rig;
  rig.robot->handle().post(SetDemo{true});
  rig.robot->run_for(std::chrono::milliseconds(300));
  EXPECT_NE(rig.robot->handle().telemetry().lift_state, "home_locked");
  EXPECT_NEAR(rig.twin->ground_truth().distance_m, 0.0, 1e-9);
  rig.robot->run_for(seconds(3));
  EXPECT_EQ(rig.robot->handle().telemetry().lift_state, "home_locked");
  EXPECT_GT(rig.twin->ground_truth().distance_m, 0.3);
}

// The robot parked so that the chamber is `offset_m` from ring R1 at (0, 0).
std::unique_ptr<Rig> parked_at_r1(double offset_m, RecordSink* next = nullptr,
                                  StorageFaultPolicy on_storage_fault = {}) {
  auto rig = std::make_unique<Rig>(1, next);
  rig->params.on_storage_fault = on_storage_fault;
  rig->site.start_pose = {-0.60 - offset_m, 0.0, 0.0};
  // Rebuild with the new start pose (the twin and the estimate agree on it).
  auto t = std::make_unique<sim::Twin>(sim::TwinParams{}, rig->params.kinematics,
                                       rig->site.start_pose, rig->site);
  rig->twin = t.get();
  rig->robot.reset();
  rig->robot =
      std::make_unique<Robot>(rig->params, rig->site, std::move(t), rig->clock, &rig->sink);
  rig->robot->run_for(seconds(2));  // lift homes
  return rig;
}

double truth(const site::Ring& r, const std::string& gas) {
  return gas == "co2" ? r.sim_flux_co2 : gas == "ch4" ? r.sim_flux_ch4 : r.sim_flux_n2o;
}

TEST(Robot, SamplingARingRecoversTheTwinsTrueFluxes) {
  auto rig = parked_at_r1(0.02);
  const auto h = rig->robot->handle();
  h.post(Sample{});
  rig->robot->run_for(seconds(20));
  EXPECT_EQ(h.telemetry().mode, RobotMode::kSampling);
  EXPECT_TRUE(rig->twin->ground_truth().chamber_sealed);
  rig->robot->run_for(seconds(330));
  EXPECT_EQ(h.telemetry().mode, RobotMode::kIdle);
  EXPECT_EQ(h.telemetry().lift_state, "home_locked");
  ASSERT_EQ(rig->sink.fluxes.size(), 6u);  // LM and HM for three gases
  EXPECT_GE(rig->sink.gas_samples, 2 * 290);
  const auto& r1 = rig->site.rings[0];
  for (const auto& f : rig->sink.fluxes) {
    std::cout << "  " << f.gas << " " << f.model << (f.best ? " (best)" : "") << ": " << f.flux
              << " " << f.units << ", true " << truth(r1, f.gas) << ", MDF " << f.mdf << "\n";
    if (!f.best) continue;
    EXPECT_NEAR(f.flux / truth(r1, f.gas), 1.0, 0.05)
        << f.gas << " " << f.model << " " << f.flux << " flags: " << f.flags;
  }
  ASSERT_EQ(rig->sink.visits.size(), 2u);
  EXPECT_EQ(rig->sink.visits.back().status, "done");
}

TEST(Robot, AChamberNinetyMillimetresOffDoesNotSeal) {
  auto rig = parked_at_r1(0.09);
  const auto h = rig->robot->handle();
  h.post(Sample{});
  rig->robot->run_for(seconds(20));
  EXPECT_TRUE(rig->twin->ground_truth().chamber_resting);
  EXPECT_FALSE(rig->twin->ground_truth().chamber_sealed);
  rig->robot->run_for(seconds(330));
  for (const auto& f : rig->sink.fluxes) {
    if (f.best) {
      EXPECT_LT(std::abs(f.flux), 0.2 * truth(rig->site.rings[0], f.gas)) << f.gas;
    }
  }
}

TEST(Robot, TheCollarSealsUpTo70MillimetresOfPlacementError) {
  for (const double offset : {0.069, 0.071}) {
    auto rig = parked_at_r1(offset);
    rig->robot->handle().post(Sample{});
    rig->robot->run_for(seconds(20));
    ASSERT_TRUE(rig->twin->ground_truth().chamber_resting) << offset;
    EXPECT_NEAR(rig->twin->ground_truth().tcp_radial_error_m, offset, 1e-3);
    EXPECT_EQ(rig->twin->ground_truth().chamber_sealed, offset <= 0.070) << offset;
  }
}

TEST(Robot, SamplingIsRefusedAwayFromRingsAndWhileMoving) {
  Rig rig;
  const auto h = rig.robot->handle();
  rig.robot->run_for(seconds(2));
  h.post(Sample{});
  rig.robot->run_for(seconds(1));
  EXPECT_NE(h.telemetry().mode, RobotMode::kSampling);
  bool refused = false;
  for (const auto& e : rig.sink.events)
    refused |= e.message.find("sampling refused") != std::string::npos;
  EXPECT_TRUE(refused);
}

TEST(Robot, ClosuresReachTheDatabase) {
  test::TempDir dir;
  const auto path = dir.path() / "s.db";
  auto site = config::load_site_file(test::source_dir() / "config" / "sites" / "demo.yaml");
  {
    db::Database database(path);
    db::migrate(database);
    db::SiteRepository(database).upsert(site);
  }
  db::RecordWriter writer(path, {});
  double chamber_k = 0.0;  // the twin's chamber air 10 s into the fit window
  {
    auto rig = parked_at_r1(0.0, &writer);
    rig->robot->handle().post(Sample{"R1"});
    rig->robot->run_for(seconds(30));
    chamber_k = rig->twin->chamber_gas().chamber_temperature_k();
    rig->robot->run_for(seconds(320));
  }
  ASSERT_TRUE(writer.flush());
  const auto s = writer.stats();
  EXPECT_EQ(s.dropped(), 0u);
  EXPECT_EQ(s.of(db::RecordKind::kFlux).written, 6u);
  db::Database database(path);
  auto count = [&](const std::string& sql) {
    auto st = database.prepare(sql);
    st.step();
    return st.column_int(0);
  };
  EXPECT_EQ(count("SELECT count(*) FROM ring_visits v JOIN rings r ON v.ring_id = r.id WHERE "
                  "r.name = 'R1' AND "
                  "v.status = 'done' AND v.ended_utc IS NOT NULL"),
            1);
  EXPECT_EQ(count("SELECT count(*) FROM runs WHERE status = 'completed'"), 1);
  EXPECT_GE(
      count("SELECT count(*) FROM gas_samples WHERE visit_id IS NOT NULL AND analyzer = 'LI-7810'"),
      290);
  EXPECT_EQ(count("SELECT count(*) FROM fluxes WHERE best = 1"), 3);
  // What a flux table needs beside the flux: the chamber and each fit's diagnostics.
  EXPECT_EQ(count("SELECT count(*) FROM ring_visits WHERE abs(chamber_area_m2 - 0.0318) < 1e-9 "
                  "AND abs(chamber_volume_m3 - 0.004244) < 1e-9"),
            1);
  // The flux term's temperature is the chamber thermistor's, not the
  // configured 15 C: the twin's air has drifted and the sun warms the chamber.
  ASSERT_GT(std::abs(chamber_k - 288.15), 0.5) << "the twin's draw is too close to tell apart";
  EXPECT_EQ(count("SELECT count(*) FROM ring_visits WHERE status = 'done' AND "
                  "abs(chamber_temperature_k - " +
                  std::to_string(chamber_k) + ") < 0.5"),
            1);
  EXPECT_EQ(count("SELECT count(*) FROM fluxes WHERE se > 0 AND aicc IS NOT NULL AND "
                  "window_start_s >= 20 AND window_end_s > window_start_s + 200"),
            6);
  // The robot's closure through the flux table export: one row per gas, the
  // best model's flux as the robot computed it.
  std::ostringstream table;
  const auto summary = db::export_dataset(database, db::ExportFormat::kFluxesCsv, {}, table);
  EXPECT_EQ(summary.rows, 3u);
  EXPECT_EQ(summary.visits, 1u);
  std::istringstream lines(table.str());
  std::string header, row;
  std::getline(lines, header);
  int rows = 0;
  while (std::getline(lines, row)) {
    ++rows;
    EXPECT_NE(row.find(",R1,"), std::string::npos) << row;
    EXPECT_NE(row.find(",done,"), std::string::npos) << row;
  }
  EXPECT_EQ(rows, 3);
}

int storage_events(const CountingSink& sink, EventLevel level) {
  int n = 0;
  for (const auto& e : sink.events) n += e.kind == "storage" && e.level == level ? 1 : 0;
  return n;
}

TEST(Robot, AStorageFaultUnderTheAbortPolicyEndsTheClosureWithTheChamberUp) {
  auto rig = parked_at_r1(0.02, nullptr, StorageFaultPolicy::kAbort);
  const auto h = rig->robot->handle();
  h.post(Sample{});
  rig->robot->run_for(seconds(30));
  ASSERT_EQ(h.telemetry().mode, RobotMode::kSampling);
  rig->sink.health_report = {false, "database or disk is full", 120, 99, 0};
  rig->robot->run_for(seconds(30));
  EXPECT_EQ(h.telemetry().mode, RobotMode::kIdle);
  EXPECT_FALSE(h.telemetry().storage.ok);
  EXPECT_EQ(h.telemetry().storage.queued, 120u);
  EXPECT_EQ(h.telemetry().lift_state, "home_locked");
  EXPECT_FALSE(rig->twin->ground_truth().chamber_sealed);
  ASSERT_FALSE(rig->sink.visits.empty());
  EXPECT_EQ(rig->sink.visits.back().status, "failed");
  EXPECT_NE(rig->sink.visits.back().message.find("disk is full"), std::string::npos);
  EXPECT_EQ(storage_events(rig->sink, EventLevel::kError), 1);  // one, not one per tick
  rig->sink.health_report = {};
  rig->robot->run_for(seconds(1));
  EXPECT_EQ(storage_events(rig->sink, EventLevel::kInfo), 1);
}

TEST(Robot, AStorageFaultUnderTheContinuePolicyLetsTheClosureFinish) {
  auto rig = parked_at_r1(0.02, nullptr, StorageFaultPolicy::kContinue);
  const auto h = rig->robot->handle();
  h.post(Sample{});
  rig->robot->run_for(seconds(30));
  rig->sink.health_report = {false, "attempt to write a readonly database", 10, 5, 0};
  rig->robot->run_for(seconds(30));
  EXPECT_EQ(h.telemetry().mode, RobotMode::kSampling);
  EXPECT_EQ(storage_events(rig->sink, EventLevel::kError), 1);
  rig->robot->run_for(seconds(300));
  EXPECT_EQ(rig->sink.fluxes.size(), 6u);
  EXPECT_EQ(rig->sink.visits.back().status, "done");
}

TEST(Robot, PostAfterTheRobotIsGoneIsRefused) {
  std::optional<RobotHandle> h;
  {
    Rig rig;
    h = rig.robot->handle();
  }
  EXPECT_FALSE(h->post(EStop{}).accepted);
}

// Parked at ring R1's staging pose, the target camera sees the collar: the
// worker's estimate goes camera -> base_link -> map through the frames tree
// and reaches telemetry, named after the surveyed ring it lies on.
TEST(Robot, AtAStagingPoseTheTargetCameraFindsTheRingInMap) {
  const geometry::Isometry3 T_base_camera =
      geometry::make_isometry({0.45, 0.0, 0.55}, {-2.4435, 0.0, -1.5708});  // config: camera_target
  site::Site site = config::load_site_file(test::source_dir() / "config" / "sites" / "demo.yaml");
  const auto& ring = site.rings.front();
  site.start_pose = {ring.p_map.x() - 1.05, ring.p_map.y(), 0.0};
  RobotParams params;
  params.executor = {time::ExecutorMode::kLockstep, 1.0};
  params.frames = {{"base_link", "camera_target", T_base_camera}};
  params.cameras = {{"target", "camera_target", {}}};
  params.demo_on_start = false;
  // This twin's receiver errs by white noise alone (TwinParams' defaults):
  // averaged, it is millimetres, with no correlated part to floor.
  params.localization.position.gnss_correlated_sigma_m = 0.0;
  params.localization.position.gnss_correlated_vertical_sigma_m = 0.0;
  sim::TwinParams tp;
  tp.seed = 5;
  tp.cameras.push_back({"target", "camera_target", {}, T_base_camera});
  auto t = std::make_unique<sim::Twin>(tp, params.kinematics, site.start_pose, site);
  const sim::Twin* twin = t.get();
  time::SimClock clock;
  CountingSink sink;
  Robot robot(params, site, std::move(t), clock, &sink);
  robot.run_for(seconds(3));
  const auto tel = robot.handle().telemetry();
  EXPECT_EQ(tel.perception_detector, "classical");
  EXPECT_TRUE(tel.perception_detected);
  EXPECT_EQ(tel.perception_ring, ring.name);
  EXPECT_TRUE(tel.perception_registered);
  EXPECT_GE(tel.perception_overlap, 0.2);
  EXPECT_GE(tel.perception_age_s, 0.0);
  EXPECT_LT(tel.perception_age_s, 1.0);  // a fresh frame every 0.5 s
  // The collar's origin is on the ground at its surveyed position; the
  // robot's own pose estimate is parked and exact to millimetres here.
  const geometry::Vec3 truth(ring.p_map.x(), ring.p_map.y(),
                             twin->terrain().height(ring.p_map.x(), ring.p_map.y()));
  std::printf("ring seen %.1f mm from the truth, overlap %.2f, %.1f ms\n",
              1e3 * (tel.p_map_ring_seen - truth).norm(), tel.perception_overlap,
              tel.perception_time_ms);
  EXPECT_LT((tel.p_map_ring_seen - truth).norm(), 0.01);
  EXPECT_LT(tel.perception_survey_offset_m, 0.01);
  const auto seen = robot.frames().lookup("map", "ring_seen");
  ASSERT_TRUE(seen);
  EXPECT_LT((seen->translation() - tel.p_map_ring_seen).norm(), 1e-9);
  // One event for the registration, not one per frame.
  int registered_events = 0;
  for (const auto& e : sink.events)
    registered_events +=
        e.kind == "perception" && e.message.find("registered") != std::string::npos;
  EXPECT_EQ(registered_events, 1);
}

}  // namespace
}  // namespace we::runtime
