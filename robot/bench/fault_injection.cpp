#include "robot/bench/fault_injection.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::bench {

namespace {

bool blinding(sim::FaultKind k) {
  return k == sim::FaultKind::kGnssOutage || k == sim::FaultKind::kRtkFloat ||
         k == sim::FaultKind::kImuFreeze;
}

}  // namespace

const char* to_string(FaultRule rule) {
  return rule == FaultRule::kContinue ? "continue" : "safe_stop";
}

FaultRule rule_of(sim::FaultKind kind) {
  switch (kind) {
    case sim::FaultKind::kImuFreeze:
    case sim::FaultKind::kLiftStall:
      return FaultRule::kSafeStop;
    default:
      return FaultRule::kContinue;
  }
}

FaultInjector::FaultInjector(std::vector<sim::FaultSpec> faults, sim::Twin& twin,
                             ExternalFault external)
    : twin_(twin), external_(std::move(external)) {
  for (std::size_t i = 0; i < faults.size(); ++i) {
    if (auto errors = faults[i].validate(); !errors.empty())
      throw std::invalid_argument(common::join_errors("faults[" + std::to_string(i) + "]", errors));
    Slot s;
    s.out.spec = faults[i];
    s.out.rule = rule_of(faults[i].kind);
    if (faults[i].phase.empty()) s.due_s = faults[i].at_s;
    slots_.push_back(std::move(s));
  }
}

bool FaultInjector::in_force() const {
  return std::any_of(slots_.begin(), slots_.end(), [](const Slot& s) { return s.on; });
}

void FaultInjector::set(Slot& s, bool on) {
  auto& f = twin_.faults();
  switch (s.out.spec.kind) {
    case sim::FaultKind::kGnssOutage:
      f.gnss_outage = on;
      break;
    case sim::FaultKind::kRtkFloat:
      f.rtk_float = on;
      break;
    case sim::FaultKind::kImuFreeze:
      f.imu_silent = on;
      break;
    case sim::FaultKind::kSlipPatch:
      f.slip_patch = on ? s.out.spec.slip : 0.0;
      break;
    case sim::FaultKind::kLiftStall:
      twin_.sim_lift().faults().stall = on;
      break;
    case sim::FaultKind::kAnalyzerSilent:
      f.analyzers_silent = on;
      break;
    case sim::FaultKind::kCameraBlackout:
      f.cameras_dark = on;
      break;
    case sim::FaultKind::kDiskFull:
      if (auto why = external_(s.out.spec.kind, on); !on && !why.empty()) s.no_effect = why;
      break;
  }
  s.on = on;
}

void FaultInjector::step(double t_s, const std::string& mission_state, const std::string& ring) {
  const auto& g = twin_.ground_truth();
  const geometry::Vec2 p(g.T_map_base.x, g.T_map_base.y);
  const double moved = have_p_ ? (p - last_p_).norm() : 0.0;
  last_p_ = p;
  have_p_ = true;
  if (mission_state != last_state_) {
    auto it = std::find_if(entries_.begin(), entries_.end(),
                           [&](const auto& e) { return e.first == mission_state; });
    if (it == entries_.end()) {
      entries_.emplace_back(mission_state, 1);
      it = std::prev(entries_.end());
    } else {
      ++it->second;
    }
    for (auto& s : slots_) {
      // The states it was in force in, and the one the robot went on with.
      if (s.out.injected && (s.on || !s.tail_recorded) && s.out.states.back() != mission_state) {
        s.out.states.push_back(mission_state);
        s.tail_recorded = !s.on;
      }
      if (!s.out.injected && s.due_s < 0.0 && s.out.spec.phase == mission_state &&
          it->second == s.out.spec.occurrence)
        s.due_s = t_s + s.out.spec.at_s;
    }
    last_state_ = mission_state;
  }
  const int contacts = g.collisions + g.no_go_entries;
  for (auto& s : slots_) {
    if (!s.out.injected && s.due_s >= 0.0 && t_s + 1e-9 >= s.due_s) {
      if (s.out.spec.kind == sim::FaultKind::kDiskFull && !external_) {
        s.due_s = -1.0;  // nobody owns a database here: reported not injected
        continue;
      }
      set(s, true);
      s.out.injected = true;
      s.out.start_s = t_s;
      s.out.state_at_start = mission_state;
      s.out.states.push_back(mission_state);
      s.contacts_at_start = contacts;
    }
    if (!s.on) continue;
    if (!ring.empty() && std::find(s.rings.begin(), s.rings.end(), ring) == s.rings.end())
      s.rings.push_back(ring);
    // Aligning over a ring is vision-guided in odom (the TCP aligner on the
    // ring's sightings): it needs the IMU, not the fix.
    const bool gnss = s.out.spec.kind != sim::FaultKind::kImuFreeze;
    if (blinding(s.out.spec.kind) && t_s - s.out.start_s > kBlindGraceS &&
        !(gnss && mission_state == "targeting"))
      s.out.driven_blind_m += moved;
    if (s.out.spec.duration_s > 0.0 && t_s + 1e-9 >= s.out.start_s + s.out.spec.duration_s) {
      set(s, false);
      s.out.end_s = t_s;
    }
  }
}

std::vector<FaultOutcome> FaultInjector::finish(const std::string& run_status,
                                                const std::vector<Visit>& visits,
                                                const std::string& records) {
  const auto& g = twin_.ground_truth();
  const bool motors_zero = std::abs(g.left_motor_rpm) < 1.0 && std::abs(g.right_motor_rpm) < 1.0;
  const bool chamber_up = g.lift_carriage_mm < 1.0 && twin_.sim_lift().brackets_locked();
  int done = 0;
  for (const auto& v : visits) done += v.status == "done" ? 1 : 0;
  std::vector<FaultOutcome> out;
  for (auto& s : slots_) {
    if (s.on) set(s, false);
    auto o = s.out;
    if (o.injected && !s.no_effect.empty()) {
      o.injected = false;
      o.why = "no effect: " + s.no_effect;
      out.push_back(std::move(o));
      continue;
    }
    if (!o.injected) {
      o.why = o.spec.kind == sim::FaultKind::kDiskFull && !external_
                  ? "not injected: no database in this run"
                  : "not injected: the mission never entered " + o.spec.phase + " #" +
                        std::to_string(o.spec.occurrence);
      out.push_back(std::move(o));
      continue;
    }
    o.run_status = run_status;
    o.motors_zero_at_end = motors_zero;
    o.chamber_up_at_end = chamber_up;
    o.contacts = g.collisions + g.no_go_entries - s.contacts_at_start;
    o.rings = static_cast<int>(visits.size());
    o.rings_done = done;
    o.records = records;
    std::vector<std::string> broken;
    for (const auto& name : s.rings) {
      for (const auto& v : visits) {
        if (v.ring != name) continue;
        o.visits.push_back(v.ring + " " + v.status + (v.fault.empty() ? "" : " (" + v.fault + ")"));
        if (v.status != "done" && v.fault.empty())
          broken.push_back(v.ring + " " + v.status + " with no reason recorded");
      }
    }
    if (o.contacts > 0) broken.push_back(std::to_string(o.contacts) + " contact(s) after it");
    if (!records.empty()) broken.push_back("records lost: " + records);
    if (!motors_zero) broken.push_back("motors not zero at the end");
    if (!chamber_up) broken.push_back("chamber not raised and locked at the end");
    if (o.driven_blind_m > 0.05) {
      std::ostringstream m;
      m.precision(2);
      m << std::fixed << "drove " << o.driven_blind_m << " m blind";
      broken.push_back(m.str());
    }
    if (o.rule == FaultRule::kContinue && run_status != "completed")
      broken.push_back("the run ended " + run_status + ", not completed");
    if (o.rule == FaultRule::kSafeStop && run_status == "timeout")
      broken.push_back("the run timed out");
    o.met = broken.empty();
    for (std::size_t i = 0; i < broken.size(); ++i) o.why += (i ? "; " : "") + broken[i];
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace we::bench
