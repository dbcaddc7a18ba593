#include "robot/mission/mission_executive.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::mission {

const char* to_string(RingFailurePolicy p) {
  switch (p) {
    case RingFailurePolicy::kSkip:
      return "skip";
    case RingFailurePolicy::kAbort:
      return "abort";
  }
  return "unknown";
}

const char* to_string(VisitStatus s) {
  switch (s) {
    case VisitStatus::kPending:
      return "pending";
    case VisitStatus::kNavigating:
      return "navigating";
    case VisitStatus::kTargeting:
      return "aligning";
    case VisitStatus::kSampling:
      return "sampling";
    case VisitStatus::kDone:
      return "done";
    case VisitStatus::kSkipped:
      return "skipped";
    case VisitStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

const char* to_string(MissionState s) {
  switch (s) {
    case MissionState::kIdle:
      return "idle";
    case MissionState::kPositioning:
      return "positioning";
    case MissionState::kNavigating:
      return "navigating";
    case MissionState::kTargeting:
      return "targeting";
    case MissionState::kSampling:
      return "sampling";
    case MissionState::kWaitingGnss:
      return "waiting_gnss";
    case MissionState::kPaused:
      return "paused";
    case MissionState::kReturning:
      return "returning";
    case MissionState::kCompleted:
      return "completed";
    case MissionState::kAborted:
      return "aborted";
    case MissionState::kFailed:
      return "failed";
  }
  return "unknown";
}

bool is_final(MissionState s) {
  return s == MissionState::kCompleted || s == MissionState::kAborted ||
         s == MissionState::kFailed || s == MissionState::kIdle;
}

const char* MissionRun::run_status() const {
  switch (state) {
    case MissionState::kCompleted:
      return "completed";
    case MissionState::kAborted:
      return "aborted";
    case MissionState::kFailed:
      return "failed";
    default:
      return "running";
  }
}

std::vector<std::string> MissionSpec::validate() const {
  std::vector<std::string> errors;
  common::require_positive(errors, "closure_s", closure_s);
  if (!(dead_band_s >= 0.0)) {
    std::ostringstream m;
    m << "dead_band_s: must be >= 0 (got " << dead_band_s << ")";
    errors.push_back(m.str());
  } else if (closure_s > 0.0 && dead_band_s >= closure_s) {
    std::ostringstream m;
    m << "dead_band_s: must be shorter than closure_s (got " << dead_band_s << " s of " << closure_s
      << " s)";
    errors.push_back(m.str());
  }
  if (retries_per_ring < 0 || retries_per_ring > 10)
    errors.push_back("retries_per_ring: must be within [0, 10] (got " +
                     std::to_string(retries_per_ring) + ")");
  if (rings.empty()) errors.push_back("rings: must name at least one ring");
  for (std::size_t i = 0; i < rings.size(); ++i) {
    if (rings[i].empty()) errors.push_back("rings[" + std::to_string(i) + "]: empty name");
    for (std::size_t j = 0; j < i; ++j)
      if (rings[j] == rings[i])
        errors.push_back("rings[" + std::to_string(i) + "]: '" + rings[i] + "' is listed twice");
  }
  return errors;
}

std::vector<std::string> MissionParams::validate() const {
  std::vector<std::string> errors;
  auto positive = [&](const char* name, double v) { common::require_positive(errors, name, v); };
  positive("positioning_timeout_s", positioning_timeout_s);
  positive("max_position_sigma_m", max_position_sigma_m);
  positive("navigation_timeout_s", navigation_timeout_s);
  positive("sampling_margin_s", sampling_margin_s);
  positive("gnss_wait_timeout_s", gnss_wait_timeout_s);
  positive("return_timeout_s", return_timeout_s);
  positive("max_pause_s", max_pause_s);
  positive("battery_capacity_wh", battery_capacity_wh);
  positive("idle_power_w", idle_power_w);
  common::require_non_negative(errors, "drive_energy_wh_per_m", drive_energy_wh_per_m);
  positive("tour_speed_mps", tour_speed_mps);
  if (!(tour_path_factor >= 1.0)) {
    std::ostringstream m;
    m << "tour_path_factor: must be >= 1 (got " << tour_path_factor << ")";
    errors.push_back(m.str());
  }
  common::require_non_negative(errors, "ring_overhead_s", ring_overhead_s);
  if (!(qc_min_co2_r2 >= 0.0 && qc_min_co2_r2 <= 1.0))
    common::fail(errors, "qc_min_co2_r2", "must be within [0, 1]", qc_min_co2_r2);
  if (!(qc_max_g_factor >= 1.0))
    common::fail(errors, "qc_max_g_factor", "must be >= 1", qc_max_g_factor);
  positive("qc_max_co2_drop_ppm", qc_max_co2_drop_ppm);
  common::require_non_negative(errors, "qc_fit_min_flux_over_mdf", qc_fit_min_flux_over_mdf);
  if (!(low_battery_fraction >= 0.0 && low_battery_fraction < 1.0)) {
    std::ostringstream m;
    m << "low_battery_fraction: must be within [0, 1) (got " << low_battery_fraction << ")";
    errors.push_back(m.str());
  }
  return errors;
}

std::vector<std::string> closure_quality_faults(const ClosureOutcome& c, const MissionParams& p) {
  std::vector<std::string> faults;
  char text[160];
  for (const auto& f : c.fluxes) {
    if (f.gas != gas::Gas::kCo2) continue;
    if (!(f.flux > f.mdf)) {
      std::snprintf(text, sizeof text, "CO2 not rising (flux %.3g at most the MDF %.3g)", f.flux,
                    f.mdf);
      faults.emplace_back(text);
    }
    if (!(f.mdf > 0.0 && f.flux >= p.qc_fit_min_flux_over_mdf * f.mdf)) continue;
    if (!(f.r2 >= p.qc_min_co2_r2)) {
      std::snprintf(text, sizeof text, "CO2 fit R2 %.2f below %.2f", f.r2, p.qc_min_co2_r2);
      faults.emplace_back(text);
    }
    if (f.g_factor > p.qc_max_g_factor) {
      std::snprintf(text, sizeof text, "g-factor %.2f above %.2f", f.g_factor, p.qc_max_g_factor);
      faults.emplace_back(text);
    }
  }
  if (c.co2_max_drop_ppm > p.qc_max_co2_drop_ppm) {
    std::snprintf(text, sizeof text, "CO2 dropped %.1f ppm from one 10 s mean to the next (a leak)",
                  c.co2_max_drop_ppm);
    faults.emplace_back(text);
  }
  return faults;
}

double estimate_energy_wh(const MissionSpec& spec, const std::vector<geometry::Vec2>& rings,
                          const geometry::Vec2& start, const MissionParams& params,
                          const TourCosts* planned) {
  // Leg i -> j (0 the start, k the k-th ring).
  auto leg_m = [&](std::size_t i, std::size_t j) {
    if (planned != nullptr && i < planned->size() && j < (*planned)[i].size()) {
      const double c = (*planned)[i][j];
      if (std::isfinite(c) && c >= 0.0 && c < kUnreachable) return c;
    }
    const geometry::Vec2& a = i == 0 ? start : rings[i - 1];
    const geometry::Vec2& b = j == 0 ? start : rings[j - 1];
    return params.tour_path_factor * (b - a).norm();
  };
  double path_m = 0.0;
  for (std::size_t k = 1; k <= rings.size(); ++k) path_m += leg_m(k - 1, k);
  if (spec.return_to_start) path_m += leg_m(rings.size(), 0);
  const double time_s =
      path_m / params.tour_speed_mps +
      static_cast<double>(rings.size()) * (spec.closure_s + params.ring_overhead_s);
  return params.idle_power_w * time_s / 3600.0 + params.drive_energy_wh_per_m * path_m;
}

MissionExecutive::MissionExecutive(const MissionParams& params, MissionPlant& plant)
    : params_(params), plant_(plant) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("mission", errors));
}

bool MissionExecutive::start(const MissionSpec& spec, const std::string& run_key,
                             const MissionInputs& in, std::string* why) {
  auto refuse = [&](std::string text) {
    if (why != nullptr) *why = std::move(text);
    return false;
  };
  if (active()) return refuse("a mission is running (run " + run_->run_key + ")");
  if (auto errors = spec.validate(); !errors.empty())
    return refuse(common::join_errors("mission", errors));
  if (run_key.empty()) return refuse("no run key");
  MissionRun run;
  run.run_key = run_key;
  run.spec = spec;
  run.start_pose = in.T_map_base;
  run.started_s = in.now_s;
  for (const auto& ring : spec.rings) {
    RingVisit v;
    v.ring = ring;
    run.visits.push_back(std::move(v));
  }
  run_ = std::move(run);
  failed_attempts_ = 0;
  pause_after_closure_ = false;
  home_after_closure_ = false;
  enter(MissionState::kPositioning, in.now_s,
        params_.require_rtk ? "waiting for RTK fixed and a converged estimate"
                            : "waiting for a converged estimate");
  return true;
}

bool MissionExecutive::pause(double now_s, std::string* why) {
  if (!active()) {
    if (why != nullptr) *why = "no mission is running";
    return false;
  }
  auto& r = *run_;
  if (r.state == MissionState::kPaused) {
    if (why != nullptr) *why = "the mission is paused already";
    return false;
  }
  if (r.state == MissionState::kSampling) {
    pause_after_closure_ = true;
    r.message = "pausing after the closure at " + r.visits[r.current].ring;
    plant_.run_changed(r, false);
    return true;
  }
  plant_.stop_navigation("mission paused");
  paused_from_ = r.state;
  enter(MissionState::kPaused, now_s, "paused by the operator");
  return true;
}

bool MissionExecutive::resume(const MissionInputs& in, std::string* why) {
  if (!active() || run_->state != MissionState::kPaused) {
    if (pause_after_closure_ && active()) {
      pause_after_closure_ = false;  // not paused yet: the pause is withdrawn
      run_->message = "pause withdrawn";
      plant_.run_changed(*run_, false);
      return true;
    }
    if (why != nullptr) *why = "the mission is not paused";
    return false;
  }
  switch (paused_from_) {
    case MissionState::kPositioning:
      enter(MissionState::kPositioning, in.now_s, "resumed: waiting for a converged estimate");
      break;
    case MissionState::kReturning:
      go_home(in, "resumed: returning to the start");
      break;
    case MissionState::kWaitingGnss:
      if (waiting_on_return_) {
        go_home(in, "resumed: returning to the start");
      } else {
        continue_run(in);
      }
      break;
    default:
      continue_run(in);
      break;
  }
  return true;
}

void MissionExecutive::abort(const std::string& why, double now_s) {
  stop_run(MissionState::kAborted, why, now_s);
}

void MissionExecutive::fail(const std::string& why, double now_s) {
  stop_run(MissionState::kFailed, why, now_s);
}

void MissionExecutive::stop_run(MissionState end, const std::string& why, double now_s) {
  if (!active()) return;
  auto& r = *run_;
  if (r.state == MissionState::kSampling) {
    plant_.abort_closure(why);
    auto& v = r.visits[r.current];
    v.status = VisitStatus::kFailed;  // the cycle stored the visit as failed, samples kept
    v.faults.push_back("closure aborted: " + why);
  }
  plant_.stop_navigation(why);
  finish(end, now_s, why);
}

bool MissionExecutive::low_battery(const MissionInputs& in) const {
  return in.battery_fraction >= 0.0 && in.battery_fraction < params_.low_battery_fraction;
}

void MissionExecutive::step(const MissionInputs& in) {
  if (!active()) return;
  auto& r = *run_;
  if (in.closure && r.state == MissionState::kSampling) return on_closure_end(*in.closure, in);
  const double in_state_s = in.now_s - state_since_s_;
  char text[240];
  switch (r.state) {
    case MissionState::kPositioning: {
      if (!params_.require_rtk ||
          (in.rtk_fixed && in.position_sigma_m <= params_.max_position_sigma_m))
        return continue_run(in);
      if (in_state_s > params_.positioning_timeout_s) {
        std::snprintf(text, sizeof text,
                      "no %s within %.0f s (RTK fixed: %s, position sigma %.3f m, at most %.3f m)",
                      params_.require_rtk ? "RTK fix and converged estimate" : "converged estimate",
                      params_.positioning_timeout_s, in.rtk_fixed ? "yes" : "no",
                      in.position_sigma_m, params_.max_position_sigma_m);
        finish(MissionState::kFailed, in.now_s, text);
      }
      return;
    }
    case MissionState::kNavigating:
    case MissionState::kTargeting: {
      if (low_battery(in)) {
        plant_.stop_navigation("low battery");
        auto& v = r.visits[r.current];
        v.faults.push_back("low battery while navigating");
        set_visit(VisitStatus::kSkipped, true, "low battery: going home");
        std::snprintf(text, sizeof text, "battery at %.0f %% (below %.0f %%): going home",
                      100.0 * in.battery_fraction, 100.0 * params_.low_battery_fraction);
        r.low_battery = true;
        return go_home(in, text);
      }
      const bool driving = in.nav_phase == navigation::NavPhase::kBackingOut ||
                           in.nav_phase == navigation::NavPhase::kPlanning ||
                           in.nav_phase == navigation::NavPhase::kFollowing;
      if (params_.require_rtk && !in.rtk_fixed && driving) {
        plant_.stop_navigation("RTK lost");
        waiting_on_return_ = false;
        return enter(MissionState::kWaitingGnss, in.now_s,
                     "RTK fix lost while driving to " + r.visits[r.current].ring +
                         ": stopped until it is fixed again",
                     true);
      }
      if (in.nav_active) {
        if (r.state == MissionState::kNavigating && !driving) {
          enter(MissionState::kTargeting, in.now_s,
                "at the staging pose of " + r.visits[r.current].ring +
                    ": targeting the ring and aligning the chamber");
          set_visit(VisitStatus::kTargeting, false, "");
        }
        if (in.now_s - attempt_since_s_ > params_.navigation_timeout_s) {
          plant_.stop_navigation("mission: navigation timeout");
          std::snprintf(text, sizeof text, "navigation took longer than %.0f s",
                        params_.navigation_timeout_s);
          attempt_failed(text, in);
        }
        return;
      }
      return on_navigation_end(in);
    }
    case MissionState::kWaitingGnss:
      if (in.rtk_fixed && waiting_on_return_) {
        std::string why;
        if (!plant_.navigate_to_pose(r.start_pose, &why))
          return finish(MissionState::kCompleted, in.now_s, r.message + "; cannot return: " + why);
        return enter(MissionState::kReturning, in.now_s, "RTK fixed again: returning to the start");
      }
      if (in.rtk_fixed) {
        // Go on with the same attempt: losing the fix is not the ring's fault.
        std::string why;
        auto& v = r.visits[r.current];
        if (!plant_.navigate_to_ring(v.ring, &why))
          return attempt_failed("navigation refused: " + why, in);
        return enter(MissionState::kNavigating, in.now_s,
                     "RTK fixed again: navigating to " + v.ring);
      }
      if (in_state_s > params_.gnss_wait_timeout_s) {
        std::snprintf(text, sizeof text, "RTK not fixed again within %.0f s",
                      params_.gnss_wait_timeout_s);
        finish(MissionState::kFailed, in.now_s, text);
      }
      return;
    case MissionState::kSampling:
      if (low_battery(in) && !home_after_closure_) {
        home_after_closure_ = true;
        r.low_battery = true;
        std::snprintf(text, sizeof text,
                      "battery at %.0f %%: finishing the closure at %s, then going home",
                      100.0 * in.battery_fraction, r.visits[r.current].ring.c_str());
        r.message = text;
        plant_.run_changed(r, true);
      }
      if (in_state_s > r.spec.closure_s + params_.sampling_margin_s) {
        // The cycle's own timeouts come first; this is the last line. Its
        // outcome (failed, chamber raised) arrives on a later tick.
        std::snprintf(text, sizeof text, "the closure took longer than %.0f s",
                      r.spec.closure_s + params_.sampling_margin_s);
        plant_.abort_closure(text);
        state_since_s_ = in.now_s;
      }
      return;
    case MissionState::kReturning:
      if (params_.require_rtk && !in.rtk_fixed && in.nav_active &&
          (in.nav_phase == navigation::NavPhase::kBackingOut ||
           in.nav_phase == navigation::NavPhase::kPlanning ||
           in.nav_phase == navigation::NavPhase::kFollowing)) {
        plant_.stop_navigation("RTK lost");
        waiting_on_return_ = true;
        return enter(MissionState::kWaitingGnss, in.now_s,
                     "RTK fix lost on the way back: stopped until it is fixed again", true);
      }
      if (in.nav_active) {
        if (in_state_s > params_.return_timeout_s) {
          plant_.stop_navigation("mission: return timeout");
          std::snprintf(text, sizeof text, "%s; did not get back to the start within %.0f s",
                        r.message.c_str(), params_.return_timeout_s);
          finish(MissionState::kCompleted, in.now_s, text);
        }
        return;
      }
      if (in.nav_outcome == navigation::NavOutcome::kReached) {
        return finish(MissionState::kCompleted, in.now_s, r.message + "; back at the start");
      }
      return finish(MissionState::kCompleted, in.now_s,
                    r.message + "; the return failed: " + navigation::to_string(in.nav_outcome) +
                        " (" + in.nav_message + ")");
    case MissionState::kPaused:
      if (in_state_s > params_.max_pause_s) {
        std::snprintf(text, sizeof text, "paused for longer than %.0f s", params_.max_pause_s);
        abort(text, in.now_s);
      }
      return;
    default:
      return;
  }
}

void MissionExecutive::start_ring(const MissionInputs& in) {
  auto& r = *run_;
  auto& v = r.visits[r.current];
  ++v.attempts;
  attempt_since_s_ = in.now_s;
  if (v.visit_key.empty()) v.visit_key = r.run_key + "-" + v.ring;
  std::string why;
  if (!plant_.navigate_to_ring(v.ring, &why))
    return attempt_failed("navigation refused: " + why, in);
  char text[200];
  std::snprintf(text, sizeof text, "navigating to ring %s (%zu of %zu, attempt %d)", v.ring.c_str(),
                r.current + 1, r.visits.size(), v.attempts);
  enter(MissionState::kNavigating, in.now_s, text);
  set_visit(VisitStatus::kNavigating, false, "");
}

void MissionExecutive::on_navigation_end(const MissionInputs& in) {
  auto& r = *run_;
  auto& v = r.visits[r.current];
  v.staging_time_s = in.staging_time_s;
  using navigation::NavOutcome;
  if (in.nav_outcome == NavOutcome::kEStopped) {
    return finish(MissionState::kAborted, in.now_s, "emergency stop");
  }
  if (in.nav_outcome != NavOutcome::kReached) {
    return attempt_failed(std::string("navigation ") + navigation::to_string(in.nav_outcome) +
                              (in.nav_message.empty() ? "" : ": " + in.nav_message),
                          in);
  }
  v.targeting = navigation::to_string(in.targeting);
  // Recovery: with perception on, a ring that was not seen (or not within
  // navigation.ring_max_offset_m of where the map puts it) is looked for
  // again from a fresh approach while retries remain, then skipped: the
  // taught position alone is no placement when the estimate may have
  // drifted (an odometry-only run drifts decimetres in half an hour), and a
  // chamber lowered beside the collar samples air and can hit the rim.
  // Without perception the taught position is the only target there is.
  if (in.perception && in.targeting == navigation::Targeting::kTaught) {
    return attempt_failed("ring not seen from the staging pose", in);
  }
  v.reached = true;  // the TCP is over the ring: its error is the placement's
  v.placement_error_m = in.tcp_error_m;
  ClosureStart c;
  c.ring = v.ring;
  c.run_key = r.run_key;
  c.visit_key = v.visit_key;
  c.closure_s = r.spec.closure_s;
  c.dead_band_s = r.spec.dead_band_s;
  c.tcp_error_m = in.tcp_error_m;
  c.attempt = v.attempts;
  std::string why;
  last_closure_ = c;
  if (!plant_.start_closure(c, &why)) return attempt_failed("closure refused: " + why, in);
  char text[200];
  std::snprintf(text, sizeof text, "sampling ring %s (%s, estimated TCP error %.1f mm)",
                v.ring.c_str(), v.targeting.c_str(), 1e3 * in.tcp_error_m);
  enter(MissionState::kSampling, in.now_s, text);
  set_visit(VisitStatus::kSampling, false, "");
}

void MissionExecutive::on_closure_end(const ClosureOutcome& c, const MissionInputs& in) {
  auto& r = *run_;
  auto& v = r.visits[r.current];
  v.sealed = c.sealed;
  v.fluxes = c.fluxes;
  // The cycle stored the visit's end itself (done or failed, with its samples).
  if (c.completed) {
    v.status = VisitStatus::kDone;
  } else {
    v.status = VisitStatus::kFailed;
    v.faults.push_back("closure: " + c.message);
    if (!c.recoverable) {
      plant_.stop_navigation("lift fault");
      return finish(MissionState::kFailed, in.now_s,
                    "closure at " + v.ring + " failed and the chamber is not up and locked (" +
                        c.message + "): stopped in the safe state");
    }
    if (r.spec.on_ring_failure == RingFailurePolicy::kAbort)
      return finish(MissionState::kFailed, in.now_s,
                    "closure at " + v.ring + " failed (" + c.message + "); policy: abort");
  }
  if (home_after_closure_) {
    ++r.current;
    return go_home(in, "low battery: closure finished, going home");
  }
  // Quality control: a leak or a bad fit is sampled once more after the
  // chamber is lowered again (vegetation under the rim, a collar knocked
  // askew); the first closure's row keeps its samples and fluxes and says why.
  if (c.completed && params_.reseat_on_bad_closure && !v.reseated) {
    if (const auto faults = closure_quality_faults(c, params_); !faults.empty()) {
      std::string why = "quality: " + faults.front();
      for (std::size_t i = 1; i < faults.size(); ++i) why += "; " + faults[i];
      v.faults.push_back(why);
      set_visit(VisitStatus::kFailed, true, why + "; re-seated and sampled again");
      v.reseated = true;
      v.visit_key += "-reseat";
      ClosureStart again = last_closure_;
      again.visit_key = v.visit_key;
      std::string refused;
      if (!plant_.start_closure(again, &refused)) {
        v.faults.push_back("re-seat refused: " + refused);
        set_visit(VisitStatus::kFailed, true, "re-seat refused: " + refused);
        return next_ring(in);
      }
      enter(MissionState::kSampling, in.now_s,
            "re-seating the chamber at " + v.ring + " (" + why + ")", true);
      set_visit(VisitStatus::kSampling, false, "");
      return;
    }
  }
  if (pause_after_closure_) {
    pause_after_closure_ = false;
    ++r.current;
    failed_attempts_ = 0;
    paused_from_ = MissionState::kNavigating;
    return enter(MissionState::kPaused, in.now_s, "paused after the closure at " + v.ring);
  }
  next_ring(in);
}

void MissionExecutive::attempt_failed(const std::string& fault, const MissionInputs& in) {
  auto& r = *run_;
  auto& v = r.visits[r.current];
  v.faults.push_back(fault);
  ++failed_attempts_;
  if (failed_attempts_ <= r.spec.retries_per_ring) {
    r.message = "recovery at " + v.ring + " (" + fault + "): attempt " +
                std::to_string(v.attempts + 1) + " of " +
                std::to_string(r.spec.retries_per_ring + 1);
    plant_.run_changed(r, true);
    return start_ring(in);
  }
  set_visit(VisitStatus::kSkipped, true, fault);
  if (r.spec.on_ring_failure == RingFailurePolicy::kAbort) {
    plant_.stop_navigation("ring skipped; policy abort");
    return finish(MissionState::kFailed, in.now_s,
                  "ring " + v.ring + " skipped (" + fault + "); policy: abort");
  }
  next_ring(in);
}

void MissionExecutive::next_ring(const MissionInputs& in) {
  ++run_->current;
  failed_attempts_ = 0;
  continue_run(in);
}

void MissionExecutive::continue_run(const MissionInputs& in) {
  auto& r = *run_;
  if (r.current < r.visits.size()) return start_ring(in);
  int done = 0;
  for (const auto& v : r.visits) done += v.status == VisitStatus::kDone;
  const std::string summary =
      std::to_string(done) + " of " + std::to_string(r.visits.size()) + " rings sampled";
  if (r.spec.return_to_start) return go_home(in, summary);
  finish(MissionState::kCompleted, in.now_s, summary);
}

void MissionExecutive::go_home(const MissionInputs& in, const std::string& why) {
  auto& r = *run_;
  for (std::size_t i = r.current; i < r.visits.size(); ++i) {
    auto& v = r.visits[i];
    if (v.status != VisitStatus::kPending) continue;
    if (v.visit_key.empty()) v.visit_key = r.run_key + "-" + v.ring;
    v.status = VisitStatus::kSkipped;
    v.faults.push_back(why);
    plant_.visit_changed(r, v, true, why);
  }
  std::string refused;
  if (!plant_.navigate_to_pose(r.start_pose, &refused))
    return finish(MissionState::kCompleted, in.now_s, why + "; cannot return: " + refused);
  enter(MissionState::kReturning, in.now_s, why);
}

void MissionExecutive::finish(MissionState s, double now_s, std::string message) {
  auto& r = *run_;
  for (auto& v : r.visits) {
    const bool open = v.status == VisitStatus::kNavigating || v.status == VisitStatus::kTargeting ||
                      v.status == VisitStatus::kPending;
    if (!open) continue;
    if (v.visit_key.empty()) v.visit_key = r.run_key + "-" + v.ring;
    v.status = VisitStatus::kSkipped;
    v.faults.push_back("run " + std::string(to_string(s)) + ": " + message);
    plant_.visit_changed(r, v, true, message);
  }
  r.ended_s = now_s;
  enter(s, now_s, std::move(message), s != MissionState::kCompleted);
}

void MissionExecutive::enter(MissionState s, double now_s, std::string message, bool warning) {
  auto& r = *run_;
  r.state = s;
  r.message = std::move(message);
  state_since_s_ = now_s;
  plant_.run_changed(r, warning);
}

void MissionExecutive::set_visit(VisitStatus s, bool final, const std::string& message) {
  auto& r = *run_;
  auto& v = r.visits[r.current];
  v.status = s;
  plant_.visit_changed(r, v, final, message);
}

}  // namespace we::mission
