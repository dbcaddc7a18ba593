#include "robot/runtime/robot.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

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
    return true;
  }
  int poses = 0;
  std::vector<Event> events;
};

struct Rig {
  explicit Rig(std::uint64_t seed = 1) {
    site = config::load_site_file(test::source_dir() / "config" / "sites" / "demo.yaml");
    params.executor = {time::ExecutorMode::kLockstep, 1.0};
    sim::TwinParams tp;
    tp.seed = seed;
    auto t = std::make_unique<sim::Twin>(tp, params.kinematics, site.start_pose);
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

TEST(Robot, StaysInsideTheSiteAndOutOfNoGoZonesOnTheDemoRoute) {
  Rig rig;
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
  for (const auto& e : rig.sink.events) saw_estop_event |= e.message.find("emergency stop") != std::string::npos;
  EXPECT_TRUE(saw_estop_event);
}

TEST(Robot, TeleopStopsWhenTheDeadManTimesOut) {
  Rig rig;
  const auto h = rig.robot->handle();
  h.post(SetDemo{false});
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

TEST(Robot, SameSeedGivesTheSameRunAndAnotherSeedADifferentOne) {
  auto final_pose = [](std::uint64_t seed) {
    Rig rig(seed);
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

TEST(Robot, PostAfterTheRobotIsGoneIsRefused) {
  std::optional<RobotHandle> h;
  {
    Rig rig;
    h = rig.robot->handle();
  }
  EXPECT_FALSE(h->post(EStop{}).accepted);
}

}  // namespace
}  // namespace we::runtime
