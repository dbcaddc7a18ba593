// The robot driving itself in the twin: plan, follow, replan, align the
// chamber; graded against the twin's truth, never the robot's own estimate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "robot/config/robot_config.hpp"
#include "robot/runtime/robot.hpp"
#include "robot/sim/twin.hpp"
#include "tests/test_paths.hpp"

namespace we::runtime {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

class EventSink : public RecordSink {
 public:
  bool offer(Record r) noexcept override {
    if (const auto* e = std::get_if<EventRecord>(&r)) events.push_back(e->event);
    return true;
  }
  bool saw(const std::string& kind, const std::string& text) const {
    for (const auto& e : events)
      if (e.kind == kind && e.message.find(text) != std::string::npos) return true;
    return false;
  }
  std::vector<Event> events;
};

// The robot as the shipped configuration builds it (cameras, perception,
// the tcp frame, the navigator), on the twin with a noise profile, in lockstep.
struct NavRig {
  explicit NavRig(const std::string& profile, std::uint64_t seed = 1,
                  const std::function<void(site::Site&)>& edit_site = {},
                  const std::function<void(config::RobotConfig&)>& edit_config = {}) {
    auto root = config::load_yaml_file(test::source_dir() / "config" / "wetexplorer.yaml");
    config::apply_override(root, "sim.profile=" + profile);
    config::apply_override(root, "sim.seed=" + std::to_string(seed));
    config::apply_override(root, "robot.loop.executor.mode=lockstep");
    config::apply_override(root, "robot.demo.on_start=false");
    config::YamlReader reader("wetexplorer.yaml");
    cfg = config::read_robot_config(root, test::source_dir() / "config", reader);
    reader.throw_if_errors();
    site = config::load_site_file(cfg.site_file);
    if (edit_site) edit_site(site);
    if (edit_config) edit_config(cfg);
    auto t = std::make_unique<sim::Twin>(cfg.twin, cfg.robot.kinematics, site.start_pose, site);
    twin = t.get();
    robot = std::make_unique<Robot>(cfg.robot, site, std::move(t), clock, &sink);
    robot->run_for(seconds(3));  // the lift homes, the estimate settles
  }
  RobotHandle handle() const { return robot->handle(); }
  /// Runs until the robot leaves `mode` (or `limit_s` passes); returns the seconds run.
  double run_while(RobotMode mode, double limit_s) {
    double t = 0.0;
    while (t < limit_s && handle().telemetry().mode == mode) {
      robot->run_for(milliseconds(50));
      t += 0.05;
    }
    return t;
  }
  const site::Ring& ring(const std::string& name) const {
    for (const auto& r : site.rings)
      if (r.name == name) return r;
    throw std::runtime_error("no ring " + name);
  }
  /// Lowers the chamber (a sampling cycle) and returns where it touched
  /// down: the true distance from the rim's centre to the ring's [m], or
  /// NaN when it never rested.
  double lower_and_measure(const std::string& name) {
    if (!handle().post(Sample{name}).accepted) return std::nan("");
    for (int i = 0; i < 300 && !twin->ground_truth().chamber_resting; ++i)
      robot->run_for(milliseconds(100));
    if (!twin->ground_truth().chamber_resting) return std::nan("");
    sealed = twin->ground_truth().chamber_sealed;
    return (twin->ground_truth().p_map_chamber - ring(name).p_map).norm();
  }
  bool sealed = false;

  config::RobotConfig cfg;
  site::Site site;
  time::SimClock clock;
  EventSink sink;
  sim::Twin* twin = nullptr;
  std::unique_ptr<Robot> robot;
};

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
  EXPECT_LT(placed, 0.005);
  EXPECT_TRUE(rig.sealed);
  EXPECT_EQ(rig.twin->ground_truth().collisions, 0);
  EXPECT_EQ(rig.twin->ground_truth().no_go_entries, 0);
  EXPECT_TRUE(rig.sink.saw("navigation", "at the staging pose of R2"));
}

INSTANTIATE_TEST_SUITE_P(Profiles, NavigationOnProfile, ::testing::Values("indoor", "outdoor"));

}  // namespace
}  // namespace we::runtime
