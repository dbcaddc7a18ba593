#pragma once

#include <cstdint>
#include <vector>

#include "robot/hal/lift_link.hpp"
#include "robot/lift/lift_protocol.hpp"

namespace we::sim {

/// The twin's STM32 lift firmware and mechanism: it speaks exactly the bytes
/// of lift_protocol.hpp. A stepper on a self-locking screw (position holds
/// without power), top and bottom limit switches, brackets that lock the
/// chamber at the top, and a chamber on a passive two-cable gimbal whose
/// rim stops on whatever is below it (cable slack = contact).
struct SimLiftParams {
  double steps_per_mm = 80.0;  ///< the mechanism's true value
  double travel_mm = 450.0;    ///< bottom switch position below the top switch
  double homing_speed_mm_s = 20.0;
  double rim_height_at_top_m = 0.40;  ///< chamber rim above the ground with the carriage at the top
  double start_position_mm = 12.0;    ///< unknown position at power-up (not homed)
};

/// Faults a test can switch on (ground truth side).
struct SimLiftFaults {
  bool stall = false;  ///< the motor does not move; the driver flags a stall
  bool top_switch_stuck_closed = false;
  bool top_switch_stuck_open = false;
  bool silent = false;  ///< the controller stops answering
};

class SimLift final : public hal::LiftLink {
 public:
  explicit SimLift(const SimLiftParams& params);

  void write(const std::vector<std::uint8_t>& bytes) override;
  std::vector<std::uint8_t> read() override;

  /// Advances the mechanism by dt [s]. `surface_height_m` is the height of
  /// what lies under the chamber rim (ground 0, or a collar's rim).
  void step(double dt, double surface_height_m);

  double carriage_mm() const { return position_steps_ / params_.steps_per_mm; }
  /// Height of the chamber rim above the ground [m].
  double rim_height_m() const { return rim_height_m_; }
  bool in_contact() const { return contact_; }
  bool brackets_locked() const { return brackets_; }
  SimLiftFaults& faults() { return faults_; }

 private:
  void handle(const lift::Frame& f);
  void reply(const lift::Frame& f);
  lift::Status status() const;

  SimLiftParams params_;
  SimLiftFaults faults_;
  lift::Decoder decoder_;
  std::vector<std::uint8_t> out_;
  double position_steps_ = 0.0;
  double velocity_ = 0.0;  // steps/s, down positive
  double target_ = 0.0;
  double max_speed_ = 0.0;
  double accel_ = 0.0;
  bool moving_ = false;
  bool homing_ = false;
  bool homed_ = false;
  bool estopped_ = false;
  bool brackets_ = true;
  bool contact_ = false;
  double rim_height_m_ = 0.0;
  lift::ErrorCode last_error_ = lift::ErrorCode::kNone;
};

}  // namespace we::sim
