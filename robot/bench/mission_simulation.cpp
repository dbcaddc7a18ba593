#include "robot/bench/mission_simulation.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace we::bench {

MissionSimulationResult run_mission_simulation(const MissionSimulationOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  runtime::RobotParams rp = opt.robot;
  rp.executor = {time::ExecutorMode::kLockstep, 1.0};
  rp.demo_on_start = false;
  time::SimClock clock;
  auto twin_owned =
      std::make_unique<sim::Twin>(opt.twin, rp.kinematics, opt.site.start_pose, opt.site);
  sim::Twin& twin = *twin_owned;
  runtime::Robot robot(rp, opt.site, std::move(twin_owned), clock, opt.sink);
  const auto h = robot.handle();
  robot.run_for(std::chrono::seconds(3));  // the lift homes, the estimate settles

  MissionSimulationResult res;
  const double timeout_s =
      opt.timeout_s > 0.0
          ? opt.timeout_s
          : 600.0 + static_cast<double>(opt.spec.rings.size()) * (opt.spec.closure_s + 600.0);
  FaultInjector faults(opt.faults, twin, opt.external_fault);
  // Every run begins in positioning: a fault tied to it (at_s 0) is in
  // force before the mission's first look at the fix.
  faults.step(0.0, "positioning", "");
  const auto accepted = h.post(runtime::StartMission{opt.spec});
  if (!accepted.accepted) {
    res.status = "refused";
    res.message = accepted.message;
    return res;
  }
  std::vector<MissionSimulationRing> truth(opt.spec.rings.size());
  geometry::Vec2 p_prev(twin.ground_truth().T_map_base.x, twin.ground_truth().T_map_base.y);
  bool resting = false;
  double t = 0.0;
  runtime::MissionTelemetry m;
  const auto step = std::chrono::milliseconds(100);
  for (; t < timeout_s; t += 0.1) {
    robot.run_for(step);
    const auto telemetry = h.telemetry();  // one snapshot a step, for the mission and the pose
    m = telemetry.mission;
    const auto& g = twin.ground_truth();
    const bool at_ring =
        m.current >= 0 && m.current < static_cast<int>(m.rings.size()) &&
        (m.state == "navigating" || m.state == "targeting" || m.state == "sampling" ||
         m.state == "waiting_gnss" || m.state == "paused");
    faults.step(t + 0.1, m.state, at_ring ? m.rings[static_cast<std::size_t>(m.current)].ring : "");
    const geometry::Vec2 p_true(g.T_map_base.x, g.T_map_base.y);
    if (g.lift_carriage_mm > 1.0 || !twin.sim_lift().brackets_locked())
      res.driven_chamber_down_m += (p_true - p_prev).norm();
    p_prev = p_true;
    // A touch-down is graded for the ring the mission is at: where the rim
    // truly rests against the true ring, and whether it truly seals.
    // (By the mission's own list: an optimised order is not the spec's. A
    // re-seat's touch-down replaces the first: the last closure is graded.)
    if (g.chamber_resting && !resting && m.current >= 0 &&
        m.current < static_cast<int>(std::min(truth.size(), m.rings.size()))) {
      auto& r = truth[static_cast<std::size_t>(m.current)];
      if (const auto* ring = twin.true_ring(m.rings[static_cast<std::size_t>(m.current)].ring)) {
        r.placement_error_mm = 1e3 * (g.p_map_chamber - ring->p_map).norm();
        r.sealed = g.chamber_sealed;
      }
    }
    resting = g.chamber_resting;
    const geometry::Vec2 p_est = telemetry.p_map_base.head<2>();
    res.final_map_error_m = (p_est - geometry::Vec2(g.T_map_base.x, g.T_map_base.y)).norm();
    if (res.final_map_error_m > res.max_map_error_m) {
      res.max_map_error_m = res.final_map_error_m;
      res.max_map_error_t_s = time::to_seconds(g.stamp);
    }
    for (auto& c : twin.take_contacts()) {
      res.contacts.push_back(
          {time::to_seconds(c.stamp),
           c.kind == sim::ContactEvent::Kind::kCollision ? "collision" : "no_go_entry", c.what,
           m.state});
    }
    if (m.state == "completed" || m.state == "aborted" || m.state == "failed") break;
  }
  const bool timed_out = t >= timeout_s;
  // After a faulted run the robot has until kSettleS to reach its safe
  // state (a faulted lift homes again once a stall frees itself): the
  // faults run out their time, and it is graded when it is still.
  constexpr double kSettleS = 180.0;
  auto settled = [&] {
    const auto& g = twin.ground_truth();
    return !faults.in_force() && g.lift_carriage_mm < 1.0 && twin.sim_lift().brackets_locked() &&
           std::abs(g.left_motor_rpm) < 1.0 && std::abs(g.right_motor_rpm) < 1.0;
  };
  for (double extra = 0.0; !opt.faults.empty() && extra < kSettleS && !settled(); extra += 0.1) {
    robot.run_for(step);
    t += 0.1;
    faults.step(t, m.state, "");
  }
  robot.stop();
  res.status = timed_out ? "timeout" : m.state;
  res.message = m.message;
  const auto& g = twin.ground_truth();
  res.collisions = g.collisions;
  res.no_go_entries = g.no_go_entries;
  res.battery_used_wh = g.energy_used_wh;
  res.distance_m = g.distance_m;
  for (std::size_t i = 0; i < m.rings.size() && i < truth.size(); ++i) {
    const auto& v = m.rings[i];
    auto r = truth[i];
    r.ring = v.ring;
    r.status = v.status;
    r.targeting = v.targeting;
    r.fault = v.fault;
    r.reached = v.reached;
    r.staging_time_s = v.staging_time_s;
    r.estimated_placement_error_mm = v.placement_error_m >= 0.0 ? 1e3 * v.placement_error_m : -1.0;
    r.attempts = v.attempts;
    r.reseated = v.reseated;
    for (const auto& ring : opt.site.rings) {
      if (ring.name != v.ring) continue;
      r.co2 = {v.co2_flux, ring.sim_flux_co2};
      r.ch4 = {v.ch4_flux, ring.sim_flux_ch4};
      r.n2o = {v.n2o_flux, ring.sim_flux_n2o};
    }
    res.sealed += r.sealed;
    res.rings.push_back(r);
  }
  std::vector<FaultInjector::Visit> visits;
  for (const auto& r : res.rings) visits.push_back({r.ring, r.status, r.fault});
  res.faults =
      faults.finish(res.status, visits, opt.audit_records ? opt.audit_records() : std::string());
  res.sim_seconds = time::to_seconds(clock.now());
  res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.realtime_factor = res.wall_seconds > 0.0 ? res.sim_seconds / res.wall_seconds : 0.0;
  return res;
}

}  // namespace we::bench
