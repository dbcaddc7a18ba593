#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "robot/hal/lift_link.hpp"
#include "robot/lift/lift_protocol.hpp"
#include "robot/time/clock.hpp"

namespace we::lift {

struct LiftParams {
  double steps_per_mm = 80.0;    ///< stepper steps per mm of carriage travel
  double max_speed_mm_s = 25.0;  ///< [mm/s]
  double accel_mm_s2 = 50.0;     ///< [mm/s^2]
  double soft_limit_mm = 440.0;  ///< never command below this [mm from the top switch]
  double lower_max_mm = 430.0;   ///< give up looking for contact here [mm]
  double overtravel_mm =
      15.0;  ///< keep lowering after contact: cable slack, gasket under the chamber's weight [mm]
  double home_timeout_s = 30.0;  ///< homing must end within this [s]
  double move_margin_s = 5.0;    ///< a move may take its ideal time plus this [s]
  double link_timeout_s = 0.5;   ///< no reply for this long is a fault [s]
  double top_clear_mm = 5.0;     ///< after leaving home, the top switch must be open past this [mm]
  /// After a fault (not an e-stop) the lift homes again, up to fault_retries
  /// times this far apart: the chamber up and locked is the robot's safe
  /// state, and a stall may be a reed or ice that frees itself. A lift
  /// that homes resets the count [s].
  double fault_retry_interval_s = 10.0;
  int fault_retries = 6;

  std::vector<std::string> validate() const;
};

enum class LiftState {
  kUnknown,  ///< not homed since power-up or a fault reset
  kHoming,
  kHomeLocked,  ///< at the top switch, brackets locked: the robot may drive
  kLowering,
  kContact,  ///< the chamber touched down; lowering the overtravel
  kSealed,   ///< resting on the collar with slack cables
  kRaising,
  kFault,
};
const char* to_string(LiftState s);

/// Host side of the chamber lift (DESIGN.md section 6 step 5): a state
/// machine over the STM32 protocol, ticked on the robot loop. Interlocks:
/// the robot may drive only when home_locked(); lowering is refused while
/// the robot moves; an e-stop stops the lift at once.
class LiftController {
 public:
  /// Throws std::invalid_argument for invalid params. `link` must outlive it.
  LiftController(const LiftParams& params, hal::LiftLink& link);

  /// Re-home and lock (also clears a fault). Returns false with a reason when refused.
  bool home(time::Time now, std::string* why = nullptr);
  /// One sampling cycle down: re-home at the top switch, release the
  /// brackets, lower until contact plus overtravel.
  bool lower(time::Time now, bool robot_moving, std::string* why = nullptr);
  /// Back up to the top switch and lock the brackets.
  bool raise(time::Time now, std::string* why = nullptr);
  void estop(time::Time now);
  /// Sends requests and reads replies, and retries a faulted lift
  /// (fault_retries); call at the control rate.
  void tick(time::Time now);

  LiftState state() const { return state_; }
  bool home_locked() const { return state_ == LiftState::kHomeLocked; }
  const std::string& fault() const { return fault_; }
  /// Homing attempts made since the last fault after which the lift homed.
  int fault_retries_used() const { return retries_used_; }
  double position_mm() const { return status_.position_steps / params_.steps_per_mm; }
  const Status& device_status() const { return status_; }
  double contact_mm() const { return contact_mm_; }
  std::uint64_t crc_errors() const { return decoder_.crc_errors(); }

 private:
  enum class Step { kNone, kHome, kLock, kRelease, kDown };
  void send(MsgType type, std::vector<std::uint8_t> payload = {});
  void send_move(double target_mm);
  void set_fault(const std::string& why);
  void start(Step step, time::Time now, double timeout_s);
  double move_time_s(double distance_mm) const;

  LiftParams params_;
  hal::LiftLink& link_;
  Decoder decoder_;
  LiftState state_ = LiftState::kUnknown;
  Step step_ = Step::kNone;
  bool then_lower_ = false;
  std::string fault_;
  Status status_;
  bool have_status_ = false;
  std::uint8_t seq_ = 0;
  time::Time last_reply_{0};
  time::Time step_deadline_{0};
  time::Time now_{0};
  bool awaiting_ = false;
  std::optional<ErrorCode> nack_;
  double contact_mm_ = 0.0;
  double target_mm_ = 0.0;
  bool estopped_ = false;  // the fault is an e-stop: only a command homes it
  time::Time fault_since_{0};
  int retries_used_ = 0;
};

}  // namespace we::lift
