#include "robot/lift/lift_controller.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"

namespace we::lift {

namespace {
constexpr auto fmt = common::format_value;
}  // namespace

std::vector<std::string> LiftParams::validate() const {
  std::vector<std::string> errors;
  auto positive = [&](const char* f, double v) { common::require_positive(errors, f, v); };
  positive("steps_per_mm", steps_per_mm);
  positive("max_speed_mm_s", max_speed_mm_s);
  positive("accel_mm_s2", accel_mm_s2);
  positive("soft_limit_mm", soft_limit_mm);
  positive("lower_max_mm", lower_max_mm);
  positive("home_timeout_s", home_timeout_s);
  positive("link_timeout_s", link_timeout_s);
  positive("top_clear_mm", top_clear_mm);
  positive("fault_retry_interval_s", fault_retry_interval_s);
  if (fault_retries < 0 || fault_retries > 1000)
    errors.push_back("fault_retries: must be within [0, 1000] (got " +
                     std::to_string(fault_retries) + ")");
  if (!(overtravel_mm >= 0.0))
    errors.push_back("overtravel_mm: must be >= 0 (got " + fmt(overtravel_mm) + ")");
  if (!(move_margin_s >= 0.0))
    errors.push_back("move_margin_s: must be >= 0 (got " + fmt(move_margin_s) + ")");
  if (lower_max_mm > soft_limit_mm) {
    errors.push_back("lower_max_mm: must not exceed soft_limit_mm (got " + fmt(lower_max_mm) +
                     " > " + fmt(soft_limit_mm) + ")");
  }
  return errors;
}

const char* to_string(LiftState s) {
  switch (s) {
    case LiftState::kUnknown:
      return "unknown";
    case LiftState::kHoming:
      return "homing";
    case LiftState::kHomeLocked:
      return "home_locked";
    case LiftState::kLowering:
      return "lowering";
    case LiftState::kContact:
      return "contact";
    case LiftState::kSealed:
      return "sealed";
    case LiftState::kRaising:
      return "raising";
    case LiftState::kFault:
      return "fault";
  }
  return "unknown";
}

LiftController::LiftController(const LiftParams& params, hal::LiftLink& link)
    : params_(params), link_(link) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("lift", errors));
}

void LiftController::send(MsgType type, std::vector<std::uint8_t> payload) {
  Frame f{++seq_, type, std::move(payload)};
  link_.write(encode(f));
  if (type != MsgType::kStatusRequest) awaiting_ = true;  // until its ACK arrives
}

void LiftController::send_move(double target_mm) {
  target_mm_ = target_mm;
  const auto steps = static_cast<std::int32_t>(std::lround(target_mm * params_.steps_per_mm));
  link_.write(encode(make_move_to(
      ++seq_, steps, static_cast<std::uint32_t>(params_.max_speed_mm_s * params_.steps_per_mm),
      static_cast<std::uint32_t>(params_.accel_mm_s2 * params_.steps_per_mm))));
  awaiting_ = true;
}

double LiftController::move_time_s(double distance_mm) const {
  return std::abs(distance_mm) / params_.max_speed_mm_s +
         params_.max_speed_mm_s / params_.accel_mm_s2 + params_.move_margin_s;
}

void LiftController::start(Step step, time::Time now, double timeout_s) {
  step_ = step;
  step_deadline_ = now + time::from_seconds(timeout_s);
}

void LiftController::set_fault(const std::string& why) {
  if (state_ == LiftState::kFault) return;
  state_ = LiftState::kFault;
  step_ = Step::kNone;
  fault_ = why;
  fault_since_ = now_;
  link_.write(encode(Frame{++seq_, MsgType::kStop, {}}));
}

bool LiftController::home(time::Time now, std::string* why) {
  if (state_ == LiftState::kHoming || state_ == LiftState::kRaising) {
    if (why) *why = "the lift is already moving up";
    return false;
  }
  fault_.clear();
  estopped_ = false;
  then_lower_ = false;
  state_ = LiftState::kHoming;
  send(MsgType::kHome);
  start(Step::kHome, now, params_.home_timeout_s);
  if (last_reply_ == time::Time(0)) last_reply_ = now;
  return true;
}

bool LiftController::lower(time::Time now, bool robot_moving, std::string* why) {
  if (robot_moving) {
    if (why) *why = "the robot is moving: the lift may not lower";
    return false;
  }
  if (state_ != LiftState::kHomeLocked && state_ != LiftState::kUnknown) {
    if (why) *why = std::string("the lift is ") + to_string(state_) + ", not home";
    return false;
  }
  // Every cycle re-homes at the top switch first (open-loop stepper).
  home(now, why);
  then_lower_ = true;
  return true;
}

bool LiftController::raise(time::Time now, std::string* why) {
  if (state_ != LiftState::kSealed && state_ != LiftState::kContact &&
      state_ != LiftState::kLowering) {
    if (why) *why = std::string("the lift is ") + to_string(state_) + ", nothing to raise";
    return false;
  }
  then_lower_ = false;
  state_ = LiftState::kRaising;
  send(MsgType::kHome);  // up to the top switch, re-zeroing on the way
  start(Step::kHome, now, params_.home_timeout_s);
  return true;
}

void LiftController::estop(time::Time /*now*/) {
  link_.write(encode(Frame{++seq_, MsgType::kEStop, {}}));
  state_ = LiftState::kFault;
  step_ = Step::kNone;
  fault_ = "e-stop";
  estopped_ = true;
}

void LiftController::tick(time::Time now) {
  now_ = now;
  if (last_reply_ == time::Time(0)) last_reply_ = now;
  send(MsgType::kStatusRequest);
  // Read what the controller said since the last tick.
  bool got_status = false;
  for (const auto& f : decoder_.feed(link_.read())) {
    last_reply_ = now;
    if (f.type == MsgType::kStatus) {
      if (auto s = parse_status(f)) {
        status_ = *s;
        have_status_ = true;
        got_status = !awaiting_;
      }
    } else if (f.type == MsgType::kAck) {
      awaiting_ = false;
    } else if (f.type == MsgType::kNack && f.payload.size() == 2) {
      awaiting_ = false;
      const auto err = static_cast<ErrorCode>(f.payload[1]);
      set_fault("the lift controller refused command 0x" +
                [&] {
                  std::ostringstream s;
                  s << std::hex << static_cast<int>(f.payload[0]);
                  return s.str();
                }() +
                ": " + to_string(err));
    }
  }
  if (time::to_seconds(now - last_reply_) > params_.link_timeout_s) {
    set_fault("no reply from the lift controller for " + fmt(time::to_seconds(now - last_reply_)) +
              " s");
    return;
  }
  if (state_ == LiftState::kFault && !estopped_ && retries_used_ < params_.fault_retries &&
      time::to_seconds(now - fault_since_) >= params_.fault_retry_interval_s) {
    ++retries_used_;
    home(now);
    return;
  }
  if (state_ == LiftState::kFault || !got_status) return;
  const double pos = position_mm();
  if (status_.has(status_flag::kStall)) return set_fault("stepper stall at " + fmt(pos) + " mm");
  if (status_.state == DeviceState::kEStopped) return set_fault("the lift controller is e-stopped");
  if (step_ != Step::kNone && now > step_deadline_) {
    return set_fault(step_ == Step::kHome ? "homing timed out: the top switch was not reached"
                                          : "lift move timed out at " + fmt(pos) + " mm");
  }
  if (status_.has(status_flag::kBottomSwitch))
    return set_fault("bottom limit switch reached at " + fmt(pos) + " mm");
  // A top switch that stays closed well below the top is stuck.
  if (pos > params_.top_clear_mm && status_.has(status_flag::kTopSwitch)) {
    return set_fault("top limit switch still closed at " + fmt(pos) + " mm: switch stuck");
  }

  switch (step_) {
    case Step::kHome:
      if (status_.state == DeviceState::kIdle && status_.has(status_flag::kHomed) &&
          status_.has(status_flag::kTopSwitch)) {
        send(MsgType::kSetBrackets, {1});
        start(Step::kLock, now, 2.0);
      }
      break;
    case Step::kLock:
      if (status_.has(status_flag::kBracketsLocked)) {
        if (then_lower_) {
          send(MsgType::kSetBrackets, {0});
          start(Step::kRelease, now, 2.0);
        } else {
          state_ = LiftState::kHomeLocked;
          step_ = Step::kNone;
          retries_used_ = 0;
        }
      }
      break;
    case Step::kRelease:
      if (!status_.has(status_flag::kBracketsLocked)) {
        state_ = LiftState::kLowering;
        send_move(params_.lower_max_mm);
        start(Step::kDown, now, move_time_s(params_.lower_max_mm));
      }
      break;
    case Step::kDown:
      if (state_ == LiftState::kLowering && status_.has(status_flag::kContact)) {
        contact_mm_ = pos;
        state_ = LiftState::kContact;
        send_move(std::min(pos + params_.overtravel_mm, params_.soft_limit_mm));
        start(Step::kDown, now, move_time_s(params_.overtravel_mm));
      } else if (status_.state == DeviceState::kIdle && std::abs(pos - target_mm_) < 0.5) {
        if (state_ == LiftState::kContact) {
          state_ = LiftState::kSealed;
          step_ = Step::kNone;
        } else {
          set_fault("no contact down to " + fmt(params_.lower_max_mm) + " mm");
        }
      }
      break;
    case Step::kNone:
      break;
  }
}

}  // namespace we::lift
