#pragma once

#include <functional>
#include <string>
#include <vector>

#include "robot/sim/sim_faults.hpp"
#include "robot/sim/twin.hpp"

namespace we::bench {

/// What the robot must do about a fault (the hardening issue's rules).
enum class FaultRule {
  /// Go on safely: the mission completes, nothing is hit, no driving blind,
  /// every acknowledged record kept (a closure the fault spoiled is recorded
  /// failed with its reason).
  kContinue,
  /// A safe stop: motors zero, the chamber raised and locked, no driving
  /// after the fault, every acknowledged record kept (or, where the fault
  /// never touched what the robot did, the mission completes).
  kSafeStop,
};
const char* to_string(FaultRule rule);
FaultRule rule_of(sim::FaultKind kind);

/// What became of one injected fault, graded against the twin's truth.
struct FaultOutcome {
  sim::FaultSpec spec;
  FaultRule rule = FaultRule::kContinue;
  bool injected = false;       ///< its trigger came during the run
  double start_s = -1.0;       ///< since the mission's start [s]
  double end_s = -1.0;         ///< when it was cleared; -1 in force to the end [s]
  std::string state_at_start;  ///< the mission's state when it began
  /// The mission's states while it was in force, in order, and the first
  /// after it ended.
  std::vector<std::string> states;
  /// Driven (truth) while a GNSS or IMU fault was in force, after a grace of
  /// kBlindGraceS for the robot to notice and stop; for a GNSS fault not
  /// counting the alignment over a ring (targeting: vision-guided in odom) [m].
  double driven_blind_m = 0.0;
  int contacts = 0;  ///< collisions and no-go entries from its start to the end
  bool motors_zero_at_end = false;
  bool chamber_up_at_end = false;  ///< carriage at the top switch, brackets locked
  std::string run_status;          ///< the run's end: completed, failed, aborted, timeout
  int rings_done = 0;              ///< visits sampled
  int rings = 0;
  /// The visits it touched: "R2 failed (analyzer silent ...)".
  std::vector<std::string> visits;
  std::string records;  ///< "" when every acknowledged record is kept, else what was lost
  bool met = false;     ///< the rule held
  std::string why;      ///< what broke the rule (empty when met)
};

/// Switches a fault the twin does not own (disk_full: whoever owns the
/// database). Switching it off returns "" when it took effect, else why it
/// did not (a full file nobody wrote to): such a fault counts as not injected.
using ExternalFault = std::function<std::string(sim::FaultKind, bool on)>;

/// Grace after a GNSS or IMU fault starts before driving counts as driving
/// blind: the position UKF's GNSS timeout plus the stop's deceleration [s].
inline constexpr double kBlindGraceS = 2.5;

/// Switches scheduled faults on and off on a twin as the mission's states
/// come, and watches what the robot does (truth side only: it reads the
/// twin's ground truth and the mission's telemetry, never the core's state).
class FaultInjector {
 public:
  /// `external` switches the faults the twin does not own (disk_full); a
  /// fault it cannot switch is reported not injected. Throws
  /// std::invalid_argument naming the first invalid spec.
  FaultInjector(std::vector<sim::FaultSpec> faults, sim::Twin& twin, ExternalFault external);

  /// Each step of the run: `t_s` since the mission's start, the mission's
  /// state and the ring it is at ("" none). Starts and ends faults, then
  /// observes.
  void step(double t_s, const std::string& mission_state, const std::string& ring);
  /// A ring visit as the run recorded it.
  struct Visit {
    std::string ring;
    std::string status;  ///< done, skipped, failed
    std::string fault;   ///< the last thing that went wrong
  };
  /// After the run: ends what is still in force and grades each fault.
  /// `records` is the database's audit ("" when nothing acknowledged is
  /// missing).
  std::vector<FaultOutcome> finish(const std::string& run_status, const std::vector<Visit>& visits,
                                   const std::string& records);

  /// A fault is switched on now.
  bool in_force() const;

 private:
  struct Slot {
    FaultOutcome out;
    bool on = false;
    double due_s = -1.0;
    int contacts_at_start = 0;
    std::vector<std::string> rings;  // current while it was in force
    std::string no_effect;           // an external fault that did not take: why
    bool tail_recorded = false;      // the first state after it ended is in states
  };
  void set(Slot& s, bool on);

  std::vector<Slot> slots_;
  sim::Twin& twin_;
  ExternalFault external_;
  std::string last_state_;
  std::vector<std::pair<std::string, int>> entries_;  // times each state was entered
  geometry::Vec2 last_p_ = geometry::Vec2::Zero();
  bool have_p_ = false;
};

}  // namespace we::bench
