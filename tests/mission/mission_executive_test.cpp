// The mission executive against a fake robot: every state's happy path,
// its timeout, and the safety rules, tick by tick with no twin.
#include "robot/mission/mission_executive.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

namespace we::mission {
namespace {

using navigation::NavOutcome;
using navigation::NavPhase;
using navigation::Targeting;

// Records every call and answers as the test says.
class FakePlant : public MissionPlant {
 public:
  bool navigate_to_ring(const std::string& ring, std::string* why) override {
    calls.push_back("navigate " + ring);
    if (!refuse_navigation.empty()) {
      *why = refuse_navigation;
      return false;
    }
    return true;
  }
  bool navigate_to_pose(const geometry::Pose2& goal, std::string*) override {
    calls.push_back("home");
    home = goal;
    return true;
  }
  void stop_navigation(const std::string& why) override { calls.push_back("stop: " + why); }
  bool start_closure(const ClosureStart& c, std::string*) override {
    calls.push_back("closure " + c.ring);
    closures.push_back(c);
    return true;
  }
  void abort_closure(const std::string& why) override { calls.push_back("abort closure: " + why); }
  void run_changed(const MissionRun& run, bool) override {
    states.push_back(to_string(run.state));
    messages.push_back(run.message);
  }
  void visit_changed(const MissionRun&, const RingVisit& v, bool final,
                     const std::string&) override {
    visits.push_back(v.ring + " " + to_string(v.status) + (final ? " final" : ""));
  }
  bool called(const std::string& c) const {
    for (const auto& x : calls)
      if (x == c) return true;
    return false;
  }
  std::string refuse_navigation;
  std::vector<std::string> calls, states, messages, visits;
  std::vector<ClosureStart> closures;
  geometry::Pose2 home;
};

MissionSpec two_rings() {
  MissionSpec s;
  s.rings = {"A", "B"};
  s.closure_s = 300.0;
  return s;
}

// The robot as the executive sees it, advanced by hand.
struct World {
  MissionInputs in;
  World() {
    in.rtk_fixed = true;
    in.position_sigma_m = 0.01;
    in.battery_fraction = 0.9;
    in.T_map_base = {1.0, 2.0, 0.5};
  }
  MissionInputs& tick(double dt = 0.1) {
    in.now_s += dt;
    return in;
  }
  void navigating() {
    in.nav_active = true;
    in.nav_phase = NavPhase::kFollowing;
    in.nav_outcome = NavOutcome::kNone;
  }
  void navigation_ends(NavOutcome o, Targeting t = Targeting::kRegistered) {
    in.nav_active = false;
    in.nav_phase = NavPhase::kIdle;
    in.nav_outcome = o;
    in.targeting = t;
    in.tcp_error_m = 0.004;
    in.staging_time_s = 14.0;
  }
  void closure_ends(const std::string& ring, bool completed, bool recoverable = true) {
    ClosureOutcome c;
    c.ring = ring;
    c.completed = completed;
    c.sealed = completed;
    c.recoverable = recoverable;
    c.message = completed ? "" : "no analyzer record for 16 s";
    if (completed) c.fluxes.push_back({gas::Gas::kCo2, "hm", 2.0, 0.99, 0.01, 1.1, 280, {}});
    in.closure = c;
  }
};

struct Fixture {
  FakePlant plant;
  MissionParams params;
  World w;
  std::unique_ptr<MissionExecutive> ex;
  explicit Fixture(MissionParams p = {}) : params(p) {
    ex = std::make_unique<MissionExecutive>(params, plant);
  }
  void step() {
    ex->step(w.tick());
    w.in.closure.reset();
  }
  MissionState state() const { return ex->run()->state; }
  /// Starts `spec` and takes the first tick (positioning passes at once).
  void start(const MissionSpec& spec = two_rings()) {
    std::string why;
    ASSERT_TRUE(ex->start(spec, "run-1", w.in, &why)) << why;
    step();
  }
  /// The navigator drives, then ends with `o`.
  void drive_and_end(NavOutcome o, Targeting t = Targeting::kRegistered) {
    w.navigating();
    step();
    w.navigation_ends(o, t);
    step();
  }
  /// Drives ring `ring` from navigation to a completed closure.
  void visit(const std::string& ring) {
    w.navigating();
    step();
    w.in.nav_phase = NavPhase::kTargeting;  // at the staging pose, looking for the ring
    step();
    EXPECT_EQ(state(), MissionState::kTargeting) << ring;
    w.navigation_ends(NavOutcome::kReached);
    step();
    ASSERT_EQ(state(), MissionState::kSampling) << ring;
    w.closure_ends(ring, true);
    step();
  }
};

// The energy of a tour: planned legs where there are plans (a prefix of
// the planned rings is priced with its own way back), straight lines times
// tour_path_factor where a leg could not be planned.
TEST(MissionEnergy, PlannedLegsReplaceTheStraightLinesWhereTheyExist) {
  MissionParams p;
  MissionSpec spec;
  spec.rings = {"A", "B"};
  spec.closure_s = 100.0;
  spec.return_to_start = true;
  const geometry::Vec2 start(0.0, 0.0);
  const std::vector<geometry::Vec2> rings = {{3.0, 0.0}, {3.0, 4.0}};
  auto energy = [&](double path_m, std::size_t n) {
    const double time_s =
        path_m / p.tour_speed_mps + static_cast<double>(n) * (spec.closure_s + p.ring_overhead_s);
    return p.idle_power_w * time_s / 3600.0 + p.drive_energy_wh_per_m * path_m;
  };
  // Straight: 3 + 4 + 5 m, times the factor.
  EXPECT_NEAR(estimate_energy_wh(spec, rings, start, p), energy(p.tour_path_factor * 12.0, 2),
              1e-9);
  TourCosts planned(3, std::vector<double>(3, kUnreachable));
  planned[0][1] = 10.0;  // start -> A
  planned[1][2] = 20.0;  // A -> B
  planned[2][0] = 30.0;  // B -> start
  planned[1][0] = 11.0;  // A -> start
  EXPECT_NEAR(estimate_energy_wh(spec, rings, start, p, &planned), energy(60.0, 2), 1e-9);
  // The mission shortened to A: its own way back.
  MissionSpec first = spec;
  first.rings = {"A"};
  EXPECT_NEAR(estimate_energy_wh(first, {rings[0]}, start, p, &planned), energy(21.0, 1), 1e-9);
  // A leg that could not be planned is priced by its straight line.
  planned[2][0] = kUnreachable;
  EXPECT_NEAR(estimate_energy_wh(spec, rings, start, p, &planned),
              energy(30.0 + p.tour_path_factor * 5.0, 2), 1e-9);
}

TEST(MissionExecutive, TheHappyPathVisitsEveryRingInOrderAndReturnsToTheStart) {
  Fixture f;
  std::string why;
  ASSERT_TRUE(f.ex->start(two_rings(), "run-1", f.w.in, &why)) << why;
  EXPECT_EQ(f.state(), MissionState::kPositioning);
  f.step();
  EXPECT_EQ(f.state(), MissionState::kNavigating);
  EXPECT_TRUE(f.plant.called("navigate A"));
  f.visit("A");
  EXPECT_EQ(f.state(), MissionState::kNavigating);
  EXPECT_TRUE(f.plant.called("navigate B"));
  f.visit("B");
  EXPECT_EQ(f.state(), MissionState::kReturning);
  EXPECT_DOUBLE_EQ(f.plant.home.x, 1.0);  // where the mission started
  f.w.navigating();
  f.step();
  f.w.navigation_ends(NavOutcome::kReached);
  f.step();
  EXPECT_EQ(f.state(), MissionState::kCompleted);
  EXPECT_FALSE(f.ex->active());
  const auto& run = *f.ex->run();
  EXPECT_STREQ(run.run_status(), "completed");
  ASSERT_EQ(run.visits.size(), 2u);
  for (const auto& v : run.visits) {
    EXPECT_EQ(v.status, VisitStatus::kDone);
    EXPECT_TRUE(v.reached);
    EXPECT_TRUE(v.sealed);
    EXPECT_EQ(v.attempts, 1);
    EXPECT_EQ(v.targeting, "registered");
    EXPECT_DOUBLE_EQ(v.placement_error_m, 0.004);
    EXPECT_DOUBLE_EQ(v.staging_time_s, 14.0);
    ASSERT_EQ(v.fluxes.size(), 1u);
  }
  ASSERT_EQ(f.plant.closures.size(), 2u);
  EXPECT_EQ(f.plant.closures[0].visit_key, "run-1-A");
  EXPECT_DOUBLE_EQ(f.plant.closures[0].closure_s, 300.0);
  // Every transition reached the plant, in order.
  const std::vector<std::string> expected = {"positioning", "navigating", "targeting",
                                             "sampling",    "navigating", "targeting",
                                             "sampling",    "returning",  "completed"};
  std::vector<std::string> got;
  for (const auto& s : f.plant.states)
    if (got.empty() || got.back() != s) got.push_back(s);
  EXPECT_EQ(got, expected);
}

TEST(MissionExecutive, ABadSpecOrASecondStartIsRefusedWithTheReason) {
  Fixture f;
  std::string why;
  MissionSpec bad = two_rings();
  bad.closure_s = -1.0;
  EXPECT_FALSE(f.ex->start(bad, "run-1", f.w.in, &why));
  EXPECT_NE(why.find("closure_s"), std::string::npos) << why;
  bad = two_rings();
  bad.rings = {"A", "A"};
  EXPECT_FALSE(f.ex->start(bad, "run-1", f.w.in, &why));
  EXPECT_NE(why.find("listed twice"), std::string::npos) << why;
  ASSERT_TRUE(f.ex->start(two_rings(), "run-1", f.w.in, &why));
  EXPECT_FALSE(f.ex->start(two_rings(), "run-2", f.w.in, &why));
  EXPECT_NE(why.find("run-1"), std::string::npos) << why;
}

TEST(MissionExecutive, PositioningWaitsForRtkAndTimesOut) {
  Fixture f;
  f.w.in.rtk_fixed = false;
  std::string why;
  ASSERT_TRUE(f.ex->start(two_rings(), "run-1", f.w.in, &why));
  for (int i = 0; i < 100; ++i) f.step();  // 10 s
  EXPECT_EQ(f.state(), MissionState::kPositioning);
  EXPECT_TRUE(f.plant.calls.empty()) << "nothing may move before RTK is fixed";
  f.w.tick(f.params.positioning_timeout_s);
  f.step();
  EXPECT_EQ(f.state(), MissionState::kFailed);
  EXPECT_NE(f.ex->run()->message.find("RTK fixed: no"), std::string::npos) << f.ex->run()->message;
  // Nothing was attempted: both rings are recorded as skipped.
  EXPECT_EQ(f.plant.visits, (std::vector<std::string>{"A skipped final", "B skipped final"}));
}

TEST(MissionExecutive, IndoorsPositioningNeedsNoRtk) {
  MissionParams p;
  p.require_rtk = false;
  Fixture f(p);
  f.w.in.rtk_fixed = false;
  f.w.in.position_sigma_m = 0.5;
  std::string why;
  ASSERT_TRUE(f.ex->start(two_rings(), "run-1", f.w.in, &why));
  f.step();
  EXPECT_EQ(f.state(), MissionState::kNavigating);
  // Nor does driving: losing a fix that never was stops nothing.
  f.w.navigating();
  f.step();
  EXPECT_EQ(f.state(), MissionState::kNavigating);
}

TEST(MissionExecutive, AFailedNavigationIsRetriedThenTheRingIsSkippedAndTheMissionGoesOn) {
  Fixture f;
  std::string why;
  f.start();
  f.w.navigating();
  f.step();
  f.w.navigation_ends(NavOutcome::kNoPath);
  f.step();
  // Recovery: a second attempt at A.
  EXPECT_EQ(f.state(), MissionState::kNavigating);
  EXPECT_EQ(f.ex->run()->visits[0].attempts, 2);
  f.w.navigating();
  f.step();
  f.w.navigation_ends(NavOutcome::kBlocked);
  f.step();
  // Retries spent: A skipped with both faults, B next.
  const auto& a = f.ex->run()->visits[0];
  EXPECT_EQ(a.status, VisitStatus::kSkipped);
  ASSERT_EQ(a.faults.size(), 2u);
  EXPECT_NE(a.faults[0].find("no_path"), std::string::npos) << a.faults[0];
  EXPECT_NE(a.faults[1].find("blocked"), std::string::npos) << a.faults[1];
  EXPECT_EQ(f.state(), MissionState::kNavigating);
  EXPECT_TRUE(f.plant.called("navigate B"));
  f.visit("B");
  f.w.navigating();
  f.step();
  f.w.navigation_ends(NavOutcome::kReached);
  f.step();
  EXPECT_EQ(f.state(), MissionState::kCompleted);
  EXPECT_NE(f.ex->run()->message.find("1 of 2 rings sampled"), std::string::npos)
      << f.ex->run()->message;
}

TEST(MissionExecutive, UnderTheAbortPolicyASkippedRingEndsTheMission) {
  Fixture f;
  auto spec = two_rings();
  spec.retries_per_ring = 0;
  spec.on_ring_failure = RingFailurePolicy::kAbort;
  std::string why;
  ASSERT_TRUE(f.ex->start(spec, "run-1", f.w.in, &why));
  f.step();
  f.w.navigating();
  f.step();
  f.w.navigation_ends(NavOutcome::kTimeout);
  f.step();
  EXPECT_EQ(f.state(), MissionState::kFailed);
  EXPECT_FALSE(f.plant.called("navigate B"));
  EXPECT_EQ(f.ex->run()->visits[1].status, VisitStatus::kSkipped);
}

TEST(MissionExecutive, ARingNotSeenIsLookedForAgainThenSkipped) {
  Fixture f;
  f.w.in.perception = true;
  std::string why;
  f.start();
  f.drive_and_end(NavOutcome::kReached, Targeting::kTaught);
  EXPECT_EQ(f.state(), MissionState::kNavigating) << "re-posed to look again";
  EXPECT_EQ(f.plant.calls.back(), "navigate A");
  f.drive_and_end(NavOutcome::kReached, Targeting::kTaught);
  // Never seen: no closure at a position the estimate alone vouches for.
  EXPECT_TRUE(f.plant.closures.empty());
  const auto& a = f.ex->run()->visits[0];
  EXPECT_EQ(a.status, VisitStatus::kSkipped);
  EXPECT_EQ(a.attempts, 2);
  EXPECT_FALSE(a.reached) << "a ring never seen was not reached";
  EXPECT_LT(a.placement_error_m, 0.0);
  ASSERT_FALSE(a.faults.empty());
  EXPECT_NE(a.faults.back().find("not seen"), std::string::npos) << a.faults.back();
  EXPECT_EQ(f.plant.calls.back(), "navigate B");
}

TEST(MissionExecutive, WithoutPerceptionTheTaughtPositionIsSampled) {
  Fixture f;
  f.w.in.perception = false;
  f.start();
  f.drive_and_end(NavOutcome::kReached, Targeting::kTaught);
  EXPECT_EQ(f.state(), MissionState::kSampling);
  EXPECT_EQ(f.ex->run()->visits[0].targeting, "taught_position");
}

TEST(MissionExecutive, AFailedClosureIsRecordedAndTheMissionGoesOn) {
  Fixture f;
  std::string why;
  f.start();
  f.drive_and_end(NavOutcome::kReached);
  f.w.closure_ends("A", false);
  f.step();
  const auto& a = f.ex->run()->visits[0];
  EXPECT_EQ(a.status, VisitStatus::kFailed);
  ASSERT_FALSE(a.faults.empty());
  EXPECT_NE(a.faults.back().find("no analyzer record"), std::string::npos);
  EXPECT_EQ(f.state(), MissionState::kNavigating);
  EXPECT_TRUE(f.plant.called("navigate B"));
}

TEST(MissionExecutive, AClosureThatLeavesTheChamberDownStopsTheMissionInTheSafeState) {
  Fixture f;
  std::string why;
  f.start();
  f.drive_and_end(NavOutcome::kReached);
  f.w.closure_ends("A", false, false);
  f.step();
  EXPECT_EQ(f.state(), MissionState::kFailed);
  EXPECT_FALSE(f.plant.called("navigate B"));
  EXPECT_FALSE(f.plant.called("home")) << "nothing may drive with the chamber not locked up";
}

TEST(MissionExecutive, TheSamplingStateHasATimeout) {
  Fixture f;
  std::string why;
  f.start();
  f.drive_and_end(NavOutcome::kReached);
  f.w.tick(300.0 + f.params.sampling_margin_s);
  f.step();
  EXPECT_TRUE(f.plant.called("abort closure: the closure took longer than 600 s"));
}

TEST(MissionExecutive, TheNavigationStateHasATimeout) {
  Fixture f;
  auto spec = two_rings();
  spec.retries_per_ring = 0;
  std::string why;
  ASSERT_TRUE(f.ex->start(spec, "run-1", f.w.in, &why));
  f.step();
  f.w.navigating();
  f.step();
  f.w.tick(f.params.navigation_timeout_s);
  f.step();
  EXPECT_TRUE(f.plant.called("stop: mission: navigation timeout"));
  EXPECT_EQ(f.ex->run()->visits[0].status, VisitStatus::kSkipped);
  EXPECT_TRUE(f.plant.called("navigate B"));
}

TEST(MissionExecutive, PauseStopsAtOnceWhileDrivingAndResumeGoesOnWithTheSameRing) {
  Fixture f;
  std::string why;
  f.start();
  f.w.navigating();
  f.step();
  ASSERT_TRUE(f.ex->pause(f.w.in.now_s, &why));
  EXPECT_EQ(f.state(), MissionState::kPaused);
  EXPECT_TRUE(f.plant.called("stop: mission paused"));
  EXPECT_FALSE(f.ex->pause(f.w.in.now_s, &why));
  f.w.navigation_ends(NavOutcome::kCancelled);
  for (int i = 0; i < 50; ++i) f.step();
  EXPECT_EQ(f.state(), MissionState::kPaused);
  ASSERT_TRUE(f.ex->resume(f.w.in, &why)) << why;
  EXPECT_EQ(f.state(), MissionState::kNavigating);
  EXPECT_EQ(f.plant.calls.back(), "navigate A");
  EXPECT_TRUE(f.ex->run()->visits[0].faults.empty()) << "a pause is not the ring's fault";
}

TEST(MissionExecutive, PauseDuringAClosureTakesEffectAfterIt) {
  Fixture f;
  std::string why;
  f.start();
  f.drive_and_end(NavOutcome::kReached);
  ASSERT_TRUE(f.ex->pause(f.w.in.now_s, &why));
  EXPECT_EQ(f.state(), MissionState::kSampling) << "the chamber stays down until the closure ends";
  f.w.closure_ends("A", true);
  f.step();
  EXPECT_EQ(f.state(), MissionState::kPaused);
  EXPECT_FALSE(f.plant.called("navigate B"));
  ASSERT_TRUE(f.ex->resume(f.w.in, &why));
  EXPECT_EQ(f.plant.calls.back(), "navigate B");
}

TEST(MissionExecutive, APauseTooLongAbortsTheRun) {
  Fixture f;
  std::string why;
  ASSERT_TRUE(f.ex->start(two_rings(), "run-1", f.w.in, &why));
  f.step();
  ASSERT_TRUE(f.ex->pause(f.w.in.now_s, &why));
  f.w.tick(f.params.max_pause_s);
  f.step();
  EXPECT_EQ(f.state(), MissionState::kAborted);
}

TEST(MissionExecutive, AbortDuringAClosureRaisesTheChamberAndRecordsEveryRing) {
  Fixture f;
  std::string why;
  f.start();
  f.drive_and_end(NavOutcome::kReached);
  f.ex->abort("aborted by the operator", f.w.in.now_s);
  EXPECT_TRUE(f.plant.called("abort closure: aborted by the operator"));
  EXPECT_EQ(f.state(), MissionState::kAborted);
  EXPECT_STREQ(f.ex->run()->run_status(), "aborted");
  EXPECT_EQ(f.ex->run()->visits[0].status, VisitStatus::kFailed);
  EXPECT_EQ(f.ex->run()->visits[1].status, VisitStatus::kSkipped);
  EXPECT_EQ(f.plant.visits.back(), "B skipped final");
  // The closure's own outcome arriving after the abort changes nothing.
  f.w.closure_ends("A", false);
  f.step();
  EXPECT_EQ(f.state(), MissionState::kAborted);
}

TEST(MissionExecutive, RtkLostWhileDrivingStopsAndWaitsThenGoesOn) {
  Fixture f;
  std::string why;
  f.start();
  f.w.navigating();
  f.step();
  f.w.in.rtk_fixed = false;
  f.step();
  EXPECT_EQ(f.state(), MissionState::kWaitingGnss);
  EXPECT_TRUE(f.plant.called("stop: RTK lost"));
  f.w.navigation_ends(NavOutcome::kCancelled);
  for (int i = 0; i < 100; ++i) f.step();
  EXPECT_EQ(f.state(), MissionState::kWaitingGnss);
  f.w.in.rtk_fixed = true;
  f.step();
  EXPECT_EQ(f.state(), MissionState::kNavigating);
  EXPECT_EQ(f.ex->run()->visits[0].attempts, 1) << "losing the fix costs no attempt";
}

// The way back is driven on the map estimate like the legs to rings: the
// executive stopped for a lost fix only on those and drove home on float.
TEST(MissionExecutive, RtkLostOnTheWayBackStopsAndWaitsThenReturns) {
  Fixture f;
  f.start();
  f.visit("A");
  f.visit("B");
  ASSERT_EQ(f.state(), MissionState::kReturning);
  f.w.navigating();
  f.step();
  f.w.in.rtk_fixed = false;
  f.step();
  EXPECT_EQ(f.state(), MissionState::kWaitingGnss);
  EXPECT_TRUE(f.plant.called("stop: RTK lost"));
  f.w.navigation_ends(NavOutcome::kCancelled);
  for (int i = 0; i < 50; ++i) f.step();
  EXPECT_EQ(f.state(), MissionState::kWaitingGnss) << "the cancelled way back ends nothing";
  const auto homes = std::count(f.plant.calls.begin(), f.plant.calls.end(), "home");
  f.w.in.rtk_fixed = true;
  f.step();
  EXPECT_EQ(f.state(), MissionState::kReturning);
  EXPECT_EQ(std::count(f.plant.calls.begin(), f.plant.calls.end(), "home"), homes + 1);
  // Paused while waiting on the way back, resume returns (not to a ring).
  f.w.navigating();
  f.step();
  f.w.in.rtk_fixed = false;
  f.step();
  ASSERT_EQ(f.state(), MissionState::kWaitingGnss);
  std::string why;
  ASSERT_TRUE(f.ex->pause(f.w.in.now_s, &why)) << why;
  f.w.in.rtk_fixed = true;
  ASSERT_TRUE(f.ex->resume(f.w.tick(), &why)) << why;
  EXPECT_EQ(f.state(), MissionState::kReturning);
  EXPECT_EQ(std::count(f.plant.calls.begin(), f.plant.calls.end(), "home"), homes + 2);
}

TEST(MissionExecutive, FailEndsTheRunFailedWithTheChamberRaised) {
  Fixture f;
  f.start();
  f.drive_and_end(NavOutcome::kReached);
  ASSERT_EQ(f.state(), MissionState::kSampling);
  f.ex->fail("IMU lost", f.w.in.now_s);
  EXPECT_TRUE(f.plant.called("abort closure: IMU lost"));
  EXPECT_EQ(f.state(), MissionState::kFailed);
  EXPECT_STREQ(f.ex->run()->run_status(), "failed");
  EXPECT_EQ(f.ex->run()->visits[0].status, VisitStatus::kFailed);
}

TEST(MissionExecutive, RtkThatNeverComesBackFailsTheRun) {
  Fixture f;
  std::string why;
  f.start();
  f.w.navigating();
  f.step();
  f.w.in.rtk_fixed = false;
  f.step();
  f.w.tick(f.params.gnss_wait_timeout_s);
  f.step();
  EXPECT_EQ(f.state(), MissionState::kFailed);
}

TEST(MissionExecutive, LowBatteryWhileDrivingGoesHomeAndSkipsTheRest) {
  Fixture f;
  std::string why;
  f.start();
  f.w.navigating();
  f.step();
  f.w.in.battery_fraction = 0.1;
  f.step();
  EXPECT_EQ(f.state(), MissionState::kReturning);
  EXPECT_TRUE(f.plant.called("home"));
  EXPECT_TRUE(f.ex->run()->low_battery);
  EXPECT_EQ(f.ex->run()->visits[0].status, VisitStatus::kSkipped);
  EXPECT_EQ(f.ex->run()->visits[1].status, VisitStatus::kSkipped);
}

TEST(MissionExecutive, LowBatteryDuringAClosureFinishesItThenGoesHome) {
  Fixture f;
  std::string why;
  f.start();
  f.drive_and_end(NavOutcome::kReached);
  f.w.in.battery_fraction = 0.1;
  f.step();
  EXPECT_EQ(f.state(), MissionState::kSampling);
  EXPECT_FALSE(f.plant.called("abort closure: low battery"));
  f.w.closure_ends("A", true);
  f.step();
  EXPECT_EQ(f.state(), MissionState::kReturning);
  EXPECT_EQ(f.ex->run()->visits[0].status, VisitStatus::kDone);
  EXPECT_EQ(f.ex->run()->visits[1].status, VisitStatus::kSkipped);
}

TEST(MissionExecutive, BadParamsThrowWithTheValue) {
  FakePlant plant;
  MissionParams p;
  p.low_battery_fraction = 1.5;
  try {
    MissionExecutive ex(p, plant);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("low_battery_fraction"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1.5"), std::string::npos) << e.what();
  }
}

// 3 m east, 4 m north, 5 m back: 12 m straight, 18 m planned at the 1.5
// factor, 90 s at 0.2 m/s plus two rings of 300 s closure and 60 s
// overhead: 810 s at 185 W plus 18 m at 0.15 Wh/m.
TEST(MissionEnergy, IsTheTourAndTheClosuresAtIdlePowerPlusDriving) {
  MissionParams p;
  MissionSpec s = two_rings();
  const std::vector<geometry::Vec2> rings = {{3.0, 0.0}, {3.0, 4.0}};
  EXPECT_NEAR(estimate_energy_wh(s, rings, {0.0, 0.0}, p), 185.0 * 810.0 / 3600.0 + 0.15 * 18.0,
              1e-9);
  s.return_to_start = false;  // 7 m straight, 10.5 m planned, 52.5 s + 720 s
  EXPECT_NEAR(estimate_energy_wh(s, rings, {0.0, 0.0}, p), 185.0 * 772.5 / 3600.0 + 0.15 * 10.5,
              1e-9);
}

}  // namespace
}  // namespace we::mission

namespace we::mission {
namespace {

ClosureOutcome closure_with_co2(double flux, double r2, double mdf, double g, double drop) {
  ClosureOutcome c;
  c.ring = "A";
  c.completed = true;
  c.sealed = true;
  c.co2_max_drop_ppm = drop;
  c.fluxes.push_back({gas::Gas::kCo2, "hm", flux, r2, mdf, g, 280, {}});
  c.fluxes.push_back({gas::Gas::kCh4, "lm", 0.0, 0.01, 0.5, 9.0, 280, {}});  // CH4 may be flat
  return c;
}

TEST(ClosureQuality, NamesEachFaultAndPassesAGoodClosure) {
  const MissionParams p;
  EXPECT_TRUE(closure_quality_faults(closure_with_co2(2.0, 0.99, 0.01, 1.2, 1.0), p).empty());
  const auto flat = closure_quality_faults(closure_with_co2(0.005, 0.99, 0.01, 1.2, 1.0), p);
  ASSERT_EQ(flat.size(), 1u);
  EXPECT_NE(flat[0].find("CO2 not rising"), std::string::npos) << flat[0];
  const auto all = closure_quality_faults(closure_with_co2(2.0, 0.3, 0.01, 6.0, 40.0), p);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_NE(all[0].find("R2 0.30 below 0.70"), std::string::npos) << all[0];
  EXPECT_NE(all[1].find("g-factor 6.00 above 4.00"), std::string::npos) << all[1];
  EXPECT_NE(all[2].find("dropped 40.0 ppm"), std::string::npos) << all[2];
  // A weak or short closure (flux 4 MDFs) is noisy, not a bad fit: its R2
  // and g-factor are not judged; it still rises.
  EXPECT_TRUE(closure_quality_faults(closure_with_co2(0.4, 0.55, 0.1, 6.0, 1.0), p).empty());
  // NaN fits (no CO2 record at all) are faults, not passes.
  EXPECT_FALSE(
      closure_quality_faults(
          closure_with_co2(std::numeric_limits<double>::quiet_NaN(), 0.99, 0.01, 1.0, 0), p)
          .empty());
}

// A one-ring mission started and driven to A's closure.
void to_sampling_at_a(Fixture& f) {
  MissionSpec one = two_rings();
  one.rings = {"A"};
  f.start(one);
  f.w.navigating();
  f.step();
  f.w.navigation_ends(NavOutcome::kReached);
  f.step();
}

// A leaking closure: the chamber goes down once more at the same ring, both
// closures are recorded (the first as failed, with why), and a second bad
// one is kept as it is (no third).
TEST(MissionExecutive, ALeakingClosureIsReseatedOnceAndBothAreRecorded) {
  for (const bool second_good : {true, false}) {
    SCOPED_TRACE(second_good ? "second closure good" : "second closure bad too");
    Fixture f;
    to_sampling_at_a(f);
    ASSERT_EQ(f.state(), MissionState::kSampling);
    f.w.in.closure = closure_with_co2(0.002, 0.2, 0.01, 1.0, 25.0);  // flat, noisy, a drop
    f.step();
    ASSERT_EQ(f.state(), MissionState::kSampling) << "re-seated";
    ASSERT_EQ(f.plant.closures.size(), 2u);
    EXPECT_EQ(f.plant.closures[0].visit_key, "run-1-A");
    EXPECT_EQ(f.plant.closures[1].visit_key, "run-1-A-reseat");
    EXPECT_EQ(f.plant.closures[1].ring, "A");
    EXPECT_EQ(f.plant.closures[1].attempt, f.plant.closures[0].attempt);
    EXPECT_TRUE(f.plant.called("closure A"));
    EXPECT_NE(f.plant.messages.back().find("re-seating the chamber at A (quality: CO2 not rising"),
              std::string::npos)
        << f.plant.messages.back();
    EXPECT_NE(std::find(f.plant.visits.begin(), f.plant.visits.end(), "A failed final"),
              f.plant.visits.end());
    f.w.in.closure = second_good ? closure_with_co2(2.0, 0.99, 0.01, 1.2, 0.5)
                                 : closure_with_co2(0.002, 0.2, 0.01, 1.0, 25.0);
    f.w.in.closure->visit_key = "run-1-A-reseat";
    f.step();
    EXPECT_EQ(f.plant.closures.size(), 2u) << "never a third closure";
    EXPECT_EQ(f.state(), MissionState::kReturning);
    const auto& v = f.ex->run()->visits[0];
    EXPECT_TRUE(v.reseated);
    EXPECT_EQ(v.status, VisitStatus::kDone);
    EXPECT_EQ(v.visit_key, "run-1-A-reseat");
    ASSERT_FALSE(v.faults.empty());
    EXPECT_NE(v.faults[0].find("quality: CO2 not rising"), std::string::npos) << v.faults[0];
    EXPECT_DOUBLE_EQ(v.fluxes[0].flux, second_good ? 2.0 : 0.002);
  }
}

TEST(MissionExecutive, QualityControlOffSamplesOnce) {
  MissionParams p;
  p.reseat_on_bad_closure = false;
  Fixture f(p);
  to_sampling_at_a(f);
  f.w.in.closure = closure_with_co2(0.002, 0.2, 0.01, 1.0, 25.0);
  f.step();
  EXPECT_EQ(f.plant.closures.size(), 1u);
  EXPECT_EQ(f.state(), MissionState::kReturning);
  EXPECT_FALSE(f.ex->run()->visits[0].reseated);
}

}  // namespace
}  // namespace we::mission
