// The robot driving itself in the twin: plan, follow, replan, align the
// chamber; graded against the twin's truth, never the robot's own estimate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <future>

#include "robot/config/robot_config.hpp"
#include "robot/navigation/planning_service.hpp"
#include "robot/runtime/robot.hpp"
#include "robot/sim/twin.hpp"
#include "tests/runtime/nav_rig.hpp"
#include "tests/test_paths.hpp"

namespace we::runtime {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

class NavigationOnProfile : public ::testing::TestWithParam<const char*> {};

TEST_P(NavigationOnProfile, DrivesToARingAndPutsTheChamberOverIt) {
  NavRig rig(GetParam(), 2);
  const auto h = rig.handle();
  ASSERT_TRUE(h.post(NavigateTo{"R2", std::nullopt, true}).accepted);
  rig.robot->run_for(milliseconds(200));
  EXPECT_EQ(h.telemetry().mode, RobotMode::kNavigating);
  const double t = rig.run_while(RobotMode::kNavigating, 120.0);
  const auto nav = h.telemetry().navigation;
  const double placed = rig.lower_and_measure("R2");
  std::printf("%s: navigation %s after %.1f s (staging %.1f s): %s; %.1f mm true at touch-down\n",
              GetParam(), nav.outcome.c_str(), t, nav.staging_time_s, nav.message.c_str(),
              1e3 * placed);
  EXPECT_EQ(nav.outcome, "reached");
  EXPECT_EQ(nav.targeting, "registered");
  EXPECT_LE(nav.tcp_error_m, 0.003);
  // The true robot is off its calibration (the chamber's mounting 3 mm, the
  // camera's 2 mm and 0.2 deg, 1 sigma): that, not the alignment, is most
  // of what is left at touch-down.
  EXPECT_LT(placed, 0.010);
  EXPECT_TRUE(rig.sealed);
  EXPECT_EQ(rig.twin->ground_truth().collisions, 0);
  EXPECT_EQ(rig.twin->ground_truth().no_go_entries, 0);
  EXPECT_TRUE(rig.sink.saw("navigation", "at the staging pose of R2"));
}

INSTANTIATE_TEST_SUITE_P(Profiles, NavigationOnProfile, ::testing::Values("indoor", "outdoor"));

// Indoors, no GNSS: the robot starts believing it is 12 cm left of where
// it truly is (the odometry drift of an earlier leg, in effect). Driving to
// R2 it registers the collar; the ring, a surveyed landmark, moves the map
// estimate onto the truth. Without the landmark update the error stays.
TEST(Navigation, ARegisteredRingCorrectsAMapEstimateThatStartedOff) {
  auto error_after = [](bool landmarks) {
    NavRig rig(
        "indoor", 4, {},
        [landmarks](config::RobotConfig& c) {
          c.robot.localization.ring_landmarks.enabled = landmarks;
        },
        nullptr, [](site::Site& s) { s.start_pose.y += 0.12; });
    const auto nav = rig.navigate({"R2", std::nullopt, true});
    EXPECT_EQ(nav.outcome, "reached") << nav.message;
    EXPECT_EQ(nav.targeting, "registered");
    const auto& g = rig.twin->ground_truth();
    const geometry::Vec2 p_est = rig.handle().telemetry().p_map_base.head<2>();
    return (p_est - geometry::Vec2(g.T_map_base.x, g.T_map_base.y)).norm();
  };
  const double with = error_after(true);
  const double without = error_after(false);
  std::printf("map estimate off the truth at R2: %.1f mm with ring landmarks, %.1f mm without\n",
              1e3 * with, 1e3 * without);
  EXPECT_LT(with, 0.03);
  EXPECT_GT(without, 0.09);
}

// A navigation looks at frames while targeting and aligning (their frames
// place the TCP) and backing out, not while following the path: there a
// frame would only add a map correction, for the cost of a render and a
// registration. With while_following the camera looks there too when a
// ring is in view.
TEST(Navigation, TheCameraLooksWhileFollowingThePathOnlyWhenAskedTo) {
  struct Frames {
    std::uint64_t following = 0, total = 0;
    NavigationTelemetry nav;
  };
  auto count = [](bool while_following) {
    NavRig rig("indoor", 2, {}, [while_following](config::RobotConfig& c) {
      c.robot.perception.while_following = while_following;
    });
    const auto h = rig.handle();
    EXPECT_TRUE(h.post(NavigateTo{"R2", std::nullopt, true}).accepted);
    Frames out;
    auto before = h.telemetry();
    for (double t = 0.0; t < 120.0; t += 0.05) {
      rig.robot->run_for(milliseconds(50));
      const auto now = h.telemetry();
      const auto added = now.perception_frames - before.perception_frames;
      if (before.navigation.phase == "following" && now.navigation.phase == "following")
        out.following += added;
      before = now;
      if (now.mode != RobotMode::kNavigating) break;
    }
    out.total = before.perception_frames;
    out.nav = before.navigation;
    return out;
  };
  const auto targeting_only = count(false);
  const auto also_following = count(true);
  std::printf(
      "frames to R2: %llu (%llu while following) by default, %llu (%llu) with "
      "while_following\n",
      static_cast<unsigned long long>(targeting_only.total),
      static_cast<unsigned long long>(targeting_only.following),
      static_cast<unsigned long long>(also_following.total),
      static_cast<unsigned long long>(also_following.following));
  for (const auto* f : {&targeting_only, &also_following}) {
    EXPECT_EQ(f->nav.outcome, "reached") << f->nav.message;
    EXPECT_EQ(f->nav.targeting, "registered");
  }
  EXPECT_GT(targeting_only.total, 3u);
  EXPECT_EQ(targeting_only.following, 0u);
  EXPECT_GT(also_following.following, 0u);
}

// An obstacle lands on the path (the operator marks it; the twin puts a
// post there): the robot stops before it and the replan goes round it.
TEST(Navigation, AnObstacleDroppedOnThePathIsAvoidedByAReplan) {
  NavRig rig("indoor", 3);
  const auto h = rig.handle();
  ASSERT_TRUE(h.post(NavigateTo{"R3", std::nullopt, true}).accepted);
  rig.robot->run_for(seconds(3));
  ASSERT_EQ(h.telemetry().navigation.phase, "following");
  const auto [path, seq] = h.navigation_path();
  ASSERT_TRUE(path);
  // 1.2 m further along the path than the robot is now.
  const auto p = h.telemetry().p_map_base;
  std::size_t i = 0;
  double best = 1e9;
  for (std::size_t k = 0; k < path->size(); ++k) {
    const double d = std::hypot((*path)[k].x - p.x(), (*path)[k].y - p.y());
    if (d < best) best = d, i = k;
  }
  double along = 0.0;
  while (i + 1 < path->size() && along < 1.2) {
    along += std::hypot((*path)[i + 1].x - (*path)[i].x, (*path)[i + 1].y - (*path)[i].y);
    ++i;
  }
  const geometry::Vec2 post((*path)[i].x, (*path)[i].y);
  rig.twin->add_obstacle({"dropped post", site::ObstacleKind::kPost, post, 0.08, 1.0});
  ASSERT_TRUE(h.post(AddObstacle{post, 0.10}).accepted);
  rig.run_while(RobotMode::kNavigating, 120.0);
  const auto nav = h.telemetry().navigation;
  EXPECT_EQ(nav.outcome, "reached") << nav.message;
  EXPECT_GE(nav.replans, 1);
  EXPECT_GT(nav.path_seq, seq);
  EXPECT_EQ(rig.twin->ground_truth().collisions, 0);
  EXPECT_EQ(rig.twin->ground_truth().no_go_entries, 0);
  EXPECT_TRUE(rig.sink.saw("navigation", "replanning"));
}

// A new goal replaces the one being driven: the path and its sequence
// number change (the dashboard refetches on every new number).
TEST(Navigation, ANewGoalReplacesThePathWithANewSequenceNumber) {
  NavRig rig("indoor", 7);
  const auto h = rig.handle();
  h.post(NavigateTo{"R2", std::nullopt, true});
  rig.robot->run_for(seconds(2));
  const auto [first, seq1] = h.navigation_path();
  ASSERT_TRUE(first);
  h.post(NavigateTo{"R4", std::nullopt, true});
  rig.robot->run_for(seconds(2));
  const auto [second, seq2] = h.navigation_path();
  ASSERT_TRUE(second);
  EXPECT_GT(seq2, seq1);
  const auto nav = h.telemetry().navigation;
  EXPECT_EQ(nav.ring, "R4");
  EXPECT_EQ(nav.path_seq, seq2);
  EXPECT_NEAR(second->back().x, nav.goal.x, 1e-9);
  EXPECT_TRUE(rig.sink.saw("navigation", "replaced by a new goal"));
}

TEST(Navigation, AnUnreachableGoalEndsAsNoPathWithoutMotion) {
  NavRig rig("indoor", 1);
  const auto h = rig.handle();
  const double before = rig.twin->ground_truth().distance_m;
  rig.navigate({"", geometry::Pose2{3.8, 2.5, 0.0}, false}, 10.0);  // in the pond
  rig.robot->run_for(seconds(1));
  const auto t = h.telemetry();
  EXPECT_EQ(t.mode, RobotMode::kIdle);
  EXPECT_EQ(t.navigation.outcome, "no_path");
  EXPECT_LT(rig.twin->ground_truth().distance_m - before, 0.005);
  // A ring the site does not have is refused at the handle.
  EXPECT_FALSE(h.post(NavigateTo{"R99", std::nullopt, true}).accepted);
}

// The e-stop in each phase: the very next control tick commands zero and
// the navigation ends e-stopped; the tracks stop within the motors' lag.
class EStopInPhase : public ::testing::TestWithParam<const char*> {};

TEST_P(EStopInPhase, StopsAtOnce) {
  const std::string phase = GetParam();
  NavRig rig("indoor", 4);
  const auto h = rig.handle();
  h.post(NavigateTo{"R2", std::nullopt, true});
  if (phase != "planning") {
    for (int i = 0; i < 1200 && h.telemetry().navigation.phase != phase; ++i)
      rig.robot->run_for(milliseconds(50));
    ASSERT_EQ(h.telemetry().navigation.phase, phase);
    if (phase != "targeting") rig.robot->run_for(milliseconds(500));  // moving
  }
  // (Planning: the e-stop lands before the control tick that would take the plan.)
  if (phase != "planning") {
    ASSERT_EQ(h.telemetry().navigation.phase, phase);
  }
  ASSERT_TRUE(h.post(EStop{}).accepted);
  rig.robot->run_for(milliseconds(40));  // one control tick (30 Hz)
  const auto t = h.telemetry();
  EXPECT_EQ(t.mode, RobotMode::kEStop);
  EXPECT_EQ(t.navigation.outcome, "e_stopped");
  EXPECT_EQ(t.left_rpm_cmd, 0.0);
  EXPECT_EQ(t.right_rpm_cmd, 0.0);
  rig.robot->run_for(milliseconds(700));
  EXPECT_LT(std::abs(rig.twin->ground_truth().twist.vx), 0.002);
  EXPECT_LT(std::abs(rig.twin->ground_truth().twist.wz), 0.005);
  // Latched: the navigator does not drive off again.
  rig.robot->run_for(seconds(2));
  EXPECT_LT(std::abs(rig.twin->ground_truth().twist.vx), 0.002);
  if (phase == "planning") {
    EXPECT_FALSE(rig.sink.saw("navigation", "planned in"));
  }
}

INSTANTIATE_TEST_SUITE_P(Phases, EStopInPhase,
                         ::testing::Values("planning", "following", "targeting", "aligning"));

// Where a closure leaves it, the chassis front (0.45 m ahead of base_link)
// can stand inside the keep-out disc (0.15 m) of the collar under the
// chamber (0.60 m ahead): the TCP a few centimetres past the ring centre,
// or the estimate moved while it stood. No plan may start in a collision;
// it backs out straight, the way the alignment brought it in, then plans.
TEST(Navigation, AStartOverACollarBacksOutBeforePlanning) {
  NavRig rig("indoor", 8, [](site::Site& s) {
    s.start_pose = {-0.55, 0.0, 0.0};  // the TCP 5 cm past R1's centre
  });
  const auto& r1 = rig.ring("R1");
  const double start_to_r1 = std::hypot(rig.twin->ground_truth().p_map_chamber.x() - r1.p_map.x(),
                                        rig.twin->ground_truth().p_map_chamber.y() - r1.p_map.y());
  ASSERT_LT(start_to_r1, 0.08) << "the rig does not start over the collar";
  const int contacts_at_start =
      rig.twin->ground_truth().collisions;  // the twin's: front on the rim
  ASSERT_TRUE(rig.handle().post(NavigateTo{"R2", std::nullopt, true}).accepted);
  rig.robot->run_for(milliseconds(100));
  EXPECT_EQ(rig.handle().telemetry().navigation.phase, "backing_out");
  rig.robot->run_for(milliseconds(100));
  EXPECT_LT(rig.twin->ground_truth().twist.vx, 0.0) << "backing out drives in reverse";
  rig.run_while(RobotMode::kNavigating, 120.0);
  EXPECT_EQ(rig.handle().telemetry().navigation.outcome, "reached")
      << rig.handle().telemetry().navigation.message;
  EXPECT_TRUE(rig.sink.saw("navigation", "backing out"));
  EXPECT_EQ(rig.twin->ground_truth().collisions, contacts_at_start) << "no new contact";
}

// On a 10 deg slope the chamber hangs plumb: it lands where its pivot is,
// 0.30 sin(10 deg) = 5 cm downhill of where the tcp frame points. The
// alignment with the gravity-aware prediction puts it on the ring; without
// it the chamber lands centimetres off.
TEST(Navigation, OnATenDegreeSlopeTheGravityCorrectionPlacesTheHangingChamber) {
  auto placed = [](bool correction) {
    NavRig rig(
        "indoor", 5,
        [](site::Site& s) {
          s.sim.slope_north = std::tan(10.0 * geometry::kPi / 180.0);
          s.start_pose = {0.0, -1.05, geometry::kPi / 2};  // below R1, facing up the slope
        },
        [&](config::RobotConfig& c) {
          c.robot.navigation.aligner.gravity_correction = correction;
        });
    EXPECT_EQ(rig.navigate({"R1", std::nullopt, true}).outcome, "reached");
    return rig.lower_and_measure("R1");
  };
  const double on = placed(true);
  const double off = placed(false);
  std::printf("10 deg slope: %.1f mm with the gravity correction, %.1f mm without\n", 1e3 * on,
              1e3 * off);
  EXPECT_LT(on, 0.005);
  EXPECT_GT(off, 0.030);
}

// Teleop at 0.3 m/s across the wet hollow, where the peat pulls the
// open-loop motors 12 % below their set-point: the velocity loop holds the
// encoders' speed at what was asked.
TEST(Navigation, TheVelocityLoopHoldsSpeedOnSoftGround) {
  auto speed = [](bool loop) {
    NavRig rig(
        "outdoor", 6,
        [](site::Site& s) {
          s.start_pose = {1.7, -1.1, 0.0};
        },
        [&](config::RobotConfig& c) { c.robot.velocity_loop.enabled = loop; });
    const auto h = rig.handle();
    double sum = 0.0;
    int n = 0;
    for (int i = 0; i < 50; ++i) {
      h.post(Teleop{{0.3, 0.0}});
      rig.robot->run_for(milliseconds(100));
      if (i < 20) continue;  // the integral builds up
      const auto t = h.telemetry();
      const double rpm = 0.5 * (t.left_rpm + t.right_rpm);
      sum += rpm / 30.0 * 2.0 * geometry::kPi / 60.0 * 0.10;  // track speed [m/s]
      ++n;
    }
    EXPECT_NE(rig.twin->ground_truth().ground_zone, nullptr);  // still in the hollow
    return sum / n;
  };
  const double with = speed(true);
  const double without = speed(false);
  std::printf("soft ground at 0.3 m/s: %.3f m/s with the velocity loop, %.3f without\n", with,
              without);
  EXPECT_NEAR(with, 0.3, 0.006);
  EXPECT_LT(without, 0.28);
}

}  // namespace
}  // namespace we::runtime

// A preview's callback runs once the worker counts itself idle, so whoever
// it answers may ask for the next preview at once. (It ran while the worker
// was still "running": a client's next request, arriving in between, was
// refused as busy, 503.)
TEST(PlanningService, APreviewAskedFromTheLastOnesCallbackIsAccepted) {
  we::navigation::PlanningService service{we::navigation::PlanningServiceParams{}};
  service.start_worker();
  std::promise<std::uint64_t> second;
  auto got = second.get_future();
  const auto first = service.submit(
      {}, we::navigation::PlanningService::Priority::kPreview, [&](we::navigation::PlanOutcome) {
        second.set_value(service.submit({}, we::navigation::PlanningService::Priority::kPreview,
                                        [](we::navigation::PlanOutcome) {}));
      });
  ASSERT_NE(first, 0u);
  ASSERT_EQ(got.wait_for(std::chrono::seconds(10)), std::future_status::ready);
  EXPECT_NE(got.get(), 0u) << "the next preview was refused as busy";
}
