#include "robot/sim/sim_lift.hpp"

#include <algorithm>
#include <cmath>

namespace we::sim {

using lift::ErrorCode;
using lift::Frame;
using lift::MsgType;

SimLift::SimLift(const SimLiftParams& params) : params_(params) {
  position_steps_ = params.start_position_mm * params.steps_per_mm;
  rim_height_m_ = params.rim_height_at_top_m - params.start_position_mm * 1e-3;
}

void SimLift::write(const std::vector<std::uint8_t>& bytes) {
  if (faults_.silent) return;
  for (const auto& f : decoder_.feed(bytes)) handle(f);
}

std::vector<std::uint8_t> SimLift::read() {
  std::vector<std::uint8_t> out;
  out.swap(out_);
  return out;
}

void SimLift::reply(const Frame& f) {
  const auto bytes = lift::encode(f);
  out_.insert(out_.end(), bytes.begin(), bytes.end());
}

lift::Status SimLift::status() const {
  lift::Status s;
  s.state = estopped_ ? lift::DeviceState::kEStopped
            : homing_ ? lift::DeviceState::kHoming
            : moving_ ? lift::DeviceState::kMoving
                      : lift::DeviceState::kIdle;
  s.position_steps = static_cast<std::int32_t>(std::lround(position_steps_));
  const bool top =
      faults_.top_switch_stuck_closed || (!faults_.top_switch_stuck_open && position_steps_ <= 0.5);
  if (top) s.flags |= lift::status_flag::kTopSwitch;
  if (position_steps_ >= params_.travel_mm * params_.steps_per_mm - 0.5)
    s.flags |= lift::status_flag::kBottomSwitch;
  if (brackets_) s.flags |= lift::status_flag::kBracketsLocked;
  if (contact_) s.flags |= lift::status_flag::kContact;
  if (faults_.stall && (moving_ || homing_)) s.flags |= lift::status_flag::kStall;
  if (homed_) s.flags |= lift::status_flag::kHomed;
  s.last_error = last_error_;
  return s;
}

void SimLift::handle(const Frame& f) {
  auto ack = [&] { reply(Frame{f.seq, MsgType::kAck, {static_cast<std::uint8_t>(f.type)}}); };
  auto nack = [&](ErrorCode e) {
    last_error_ = e;
    reply(lift::make_nack(f.seq, f.type, e));
  };
  switch (f.type) {
    case MsgType::kPing:
      return ack();
    case MsgType::kStatusRequest:
      return reply(lift::make_status(f.seq, status()));
    case MsgType::kHome:
      estopped_ = false;
      homing_ = true;
      moving_ = false;
      max_speed_ = params_.homing_speed_mm_s * params_.steps_per_mm;
      return ack();
    case MsgType::kMoveTo: {
      if (f.payload.size() != 12) return nack(ErrorCode::kBadArgument);
      if (estopped_) return nack(ErrorCode::kEStopLatched);
      if (!homed_) return nack(ErrorCode::kNotHomed);
      if (brackets_) return nack(ErrorCode::kBracketsLocked);
      auto get = [&](int o) {
        return static_cast<std::uint32_t>(f.payload[o]) |
               static_cast<std::uint32_t>(f.payload[o + 1]) << 8 |
               static_cast<std::uint32_t>(f.payload[o + 2]) << 16 |
               static_cast<std::uint32_t>(f.payload[o + 3]) << 24;
      };
      const auto target = static_cast<std::int32_t>(get(0));
      if (target < 0 || target > params_.travel_mm * params_.steps_per_mm)
        return nack(ErrorCode::kOutOfRange);
      if (get(4) == 0 || get(8) == 0) return nack(ErrorCode::kBadArgument);
      target_ = target;
      max_speed_ = get(4);
      accel_ = get(8);
      moving_ = true;
      return ack();
    }
    case MsgType::kStop:
      moving_ = false;
      homing_ = false;
      velocity_ = 0.0;
      return ack();
    case MsgType::kEStop:
      estopped_ = true;
      moving_ = false;
      homing_ = false;
      velocity_ = 0.0;
      return ack();
    case MsgType::kSetBrackets:
      if (f.payload.size() != 1) return nack(ErrorCode::kBadArgument);
      if (f.payload[0] == 1 && position_steps_ > 0.5)
        return nack(ErrorCode::kOutOfRange);  // locks only at the top
      if (moving_ || homing_) return nack(ErrorCode::kBadArgument);
      brackets_ = f.payload[0] == 1;
      return ack();
    default:
      return nack(ErrorCode::kUnknownCommand);
  }
}

void SimLift::step(double dt, double surface_height_m) {
  if (!faults_.stall) {
    if (homing_) {
      // Up at homing speed until the top switch closes; that point becomes zero.
      position_steps_ -= max_speed_ * dt;
      const bool top = faults_.top_switch_stuck_closed ||
                       (!faults_.top_switch_stuck_open && position_steps_ <= 0.0);
      if (top) {
        if (!faults_.top_switch_stuck_closed) position_steps_ = 0.0;
        homing_ = false;
        homed_ = true;
        if (faults_.top_switch_stuck_closed) position_steps_ = 0.0;  // zeroed wherever it was
      } else if (position_steps_ < -20.0 * params_.steps_per_mm) {
        position_steps_ = -20.0 * params_.steps_per_mm;  // mechanical end stop above the switch
      }
    } else if (moving_) {
      const double d = target_ - position_steps_;
      const double dir = d >= 0.0 ? 1.0 : -1.0;
      const double v_stop = std::sqrt(2.0 * accel_ * std::abs(d));
      const double v_want = dir * std::min(max_speed_, v_stop);
      const double dv = std::clamp(v_want - velocity_, -accel_ * dt, accel_ * dt);
      velocity_ += dv;
      position_steps_ += velocity_ * dt;
      if (std::abs(target_ - position_steps_) < 0.5 || (d > 0) != (target_ - position_steps_ > 0)) {
        position_steps_ = target_;
        velocity_ = 0.0;
        moving_ = false;
      }
      const double bottom = params_.travel_mm * params_.steps_per_mm;
      if (position_steps_ >= bottom) {
        position_steps_ = bottom;
        moving_ = false;
        velocity_ = 0.0;
      }
    }
  }
  // The chamber hangs from the carriage and stops on the surface below it.
  const double free_rim =
      params_.rim_height_at_top_m - position_steps_ / params_.steps_per_mm * 1e-3;
  contact_ = free_rim <= surface_height_m;
  rim_height_m_ = std::max(free_rim, surface_height_m);
}

}  // namespace we::sim
