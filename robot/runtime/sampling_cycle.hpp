#pragma once

#include <optional>
#include <string>
#include <vector>

#include "robot/gas/flux.hpp"
#include "robot/hal/analyzer.hpp"
#include "robot/lift/lift_controller.hpp"
#include "robot/mission/mission.hpp"
#include "robot/runtime/outbox.hpp"

namespace we::runtime {

/// The sampling cycle at a ring (DESIGN.md section 6 step 5).
struct SamplingParams {
  double closure_s = 300.0;  ///< chamber closed this long (the paper's five minutes) [s]
  double max_tcp_ring_distance_m =
      0.25;  ///< a ring must be this close under the chamber to start [m]
  gas::Chamber
      chamber;  ///< the robot's chamber: area, volume, and P and T until sensors report them
  gas::FluxParams flux;      ///< dead band, crop, model choice
  double gas_poll_hz = 2.0;  ///< analyzer intake (they report at 1 Hz) [Hz]
  /// No analyzer record for this long while the chamber is down: the closure
  /// fails with the reason and the chamber goes up [s].
  double analyzer_silence_s = 15.0;
  /// Lowering until sealed, or raising until home and locked, longer than
  /// this: the closure fails (the lift's own faults come sooner) [s].
  double lift_timeout_s = 120.0;
  std::vector<std::string> validate() const;
};

using mission::ClosureOutcome;
using mission::ClosureStart;
using mission::GasFlux;

/// Lower, close, read the analyzers, compute and store the fluxes, raise:
/// the cycle as a step function on the robot loop. Its visit row, gas
/// samples and fluxes go to the outbox; the caller owns the run.
class SamplingCycle {
 public:
  /// `lift` and `outbox` outlive the cycle. Throws std::invalid_argument on
  /// invalid params.
  SamplingCycle(const SamplingParams& params, std::string site, lift::LiftController& lift,
                Outbox& outbox);

  /// Starts lowering; false (and `why`) when the lift refuses or a cycle runs.
  bool start(const ClosureStart& request, time::Time now, std::string* why);
  /// One control tick: phase changes, closure time, analyzer silence.
  void step(time::Time now);
  /// An analyzer's record: kept and stored while the chamber is down.
  void on_record(const std::string& analyzer, const hal::AnalyzerRecord& record);
  /// Ends the cycle now, chamber up; what was measured is kept.
  void abort(const std::string& why, time::Time now);

  bool active() const { return run_.has_value(); }
  /// The outcome of the last cycle, once (empty while one runs).
  std::optional<ClosureOutcome> take_outcome();
  /// "" or "<ring>: lowering|closure|raising".
  std::string phase_text() const;
  /// Since the chamber touched down [s]; 0 before.
  double closure_elapsed_s(time::Time now) const;
  /// The closure's newest analyzer record (empty visit key when none).
  LiveGas live_gas() const;
  const SamplingParams& params() const { return params_; }

 private:
  struct Run {
    enum class Phase { kLowering, kClosure, kRaising } phase = Phase::kLowering;
    ClosureStart request;
    double closure_s = 0.0;
    gas::FluxParams flux;
    time::Time phase_since{0};
    std::optional<time::Time> contact;
    std::optional<time::Time> last_record;
    bool sealed = false;
    /// Every analyzer record of the closure; a gas an analyzer does not
    /// measure is NaN, so each record carries its own analyzer's H2O.
    std::vector<gas::ClosureSample> samples;
    std::string last_analyzer;  ///< whose record samples.back() is
    std::vector<GasFlux> fluxes;
    /// The flux term's chamber temperature, measured (0 until a flux used one) [K].
    double measured_temperature_k = 0.0;
  };
  void finish_closure(time::Time now);
  void end(bool completed, bool recoverable, const std::string& message);
  VisitRecord visit_record(const char* status, bool final, std::string message) const;

  SamplingParams params_;
  std::string site_;
  lift::LiftController& lift_;
  Outbox& outbox_;
  std::optional<Run> run_;
  std::optional<ClosureOutcome> outcome_;
};

}  // namespace we::runtime
