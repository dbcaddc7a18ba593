#pragma once
// The robot as the shipped configuration builds it, on the twin in
// lockstep: the rig of the navigation and mission tests.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <string>

#include "robot/config/robot_config.hpp"
#include "robot/runtime/robot.hpp"
#include "robot/sim/twin.hpp"
#include "tests/test_paths.hpp"

namespace we::runtime {

class EventSink : public RecordSink {
 public:
  bool offer(Record r) noexcept override {
    if (const auto* e = std::get_if<EventRecord>(&r)) events.push_back(e->event);
    if (next != nullptr) next->offer(std::move(r));
    return true;
  }
  bool saw(const std::string& kind, const std::string& text) const {
    for (const auto& e : events)
      if (e.kind == kind && e.message.find(text) != std::string::npos) return true;
    return false;
  }
  std::vector<Event> events;
  RecordSink* next = nullptr;  // optionally pass records on (to the database)
};

// The robot as the shipped configuration builds it (cameras, perception,
// the tcp frame, the navigator), on the twin with a noise profile, in lockstep.
struct NavRig {
  explicit NavRig(const std::string& profile, std::uint64_t seed = 1,
                  const std::function<void(site::Site&)>& edit_site = {},
                  const std::function<void(config::RobotConfig&)>& edit_config = {},
                  RecordSink* next = nullptr,
                  const std::function<void(site::Site&)>& edit_robot_site = {}) {
    sink.next = next;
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
    // The robot may know less than the world holds (a collar set since the survey).
    site::Site robot_site = site;
    if (edit_robot_site) edit_robot_site(robot_site);
    robot = std::make_unique<Robot>(cfg.robot, robot_site, std::move(t), clock, &sink);
    robot->run_for(std::chrono::seconds(3));  // the lift homes, the estimate settles
  }
  RobotHandle handle() const { return robot->handle(); }
  /// Runs until the robot leaves `mode` (or `limit_s` passes); returns the seconds run.
  double run_while(RobotMode mode, double limit_s) {
    double t = 0.0;
    while (t < limit_s && handle().telemetry().mode == mode) {
      robot->run_for(std::chrono::milliseconds(50));
      t += 0.05;
    }
    return t;
  }
  /// Posts `cmd` and runs until the navigation ends (or `limit_s` passes).
  NavigationTelemetry navigate(const NavigateTo& cmd, double limit_s = 120.0) {
    EXPECT_TRUE(handle().post(cmd).accepted);
    robot->run_for(std::chrono::milliseconds(100));
    run_while(RobotMode::kNavigating, limit_s);
    return handle().telemetry().navigation;
  }
  const site::Ring& ring(const std::string& name) const {
    for (const auto& r : site.rings)
      if (r.name == name) return r;
    throw std::runtime_error("no ring " + name);
  }
  /// Where the ring truly is: the twin's world (the profile moves each
  /// collar from the site file's survey by sim.ring_survey_sigma_m).
  const site::Ring& true_ring(const std::string& name) const {
    if (const auto* r = twin->true_ring(name)) return *r;
    throw std::runtime_error("no ring " + name + " in the twin's world");
  }
  /// Lowers the chamber (a sampling cycle) and returns where it touched
  /// down: the true distance from the rim's centre to the true ring's [m], or
  /// NaN when it never rested.
  double lower_and_measure(const std::string& name) {
    if (!handle().post(Sample{name}).accepted) return std::nan("");
    for (int i = 0; i < 300 && !twin->ground_truth().chamber_resting; ++i)
      robot->run_for(std::chrono::milliseconds(100));
    if (!twin->ground_truth().chamber_resting) return std::nan("");
    sealed = twin->ground_truth().chamber_sealed;
    return (twin->ground_truth().p_map_chamber - true_ring(name).p_map).norm();
  }
  bool sealed = false;

  config::RobotConfig cfg;
  site::Site site;
  time::SimClock clock;
  EventSink sink;
  sim::Twin* twin = nullptr;
  std::unique_ptr<Robot> robot;
};

}  // namespace we::runtime
