#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace we::sim {

/// Faults switched on and off while the twin runs (fault injection,
/// robot/bench/fault_injection.hpp): the core is not told, it sees what the
/// devices then send, or do not. All off by default. The random streams
/// draw as they would without the fault, so the rest of a seeded run is
/// the same world.
struct TwinFaults {
  bool gnss_outage = false;       ///< no fix: NAV-PVT with fix type 0, no RTK, no heading
  bool rtk_float = false;         ///< RTK float: the float sigma, carrier solution 1
  bool imu_silent = false;        ///< the IMU delivers no samples (a hung USB link)
  double slip_patch = 0.0;        ///< each track slips at least this ratio (slurry) [0, 0.9]
  bool analyzers_silent = false;  ///< neither analyzer sends a record
  bool cameras_dark = false;      ///< no camera delivers a frame (a USB hub lost)
};

/// The faults a scheduled injection can put into a run (issue "Hardening").
enum class FaultKind {
  kGnssOutage,      ///< no fix at all (a hedge, a tree line)
  kRtkFloat,        ///< corrections lost: RTK float
  kImuFreeze,       ///< the IMU stops delivering samples
  kSlipPatch,       ///< slurry: the tracks slip at FaultSpec::slip
  kLiftStall,       ///< the lift's motor cannot move (a jam); its driver flags a stall
  kAnalyzerSilent,  ///< both gas analyzers stop sending
  kCameraBlackout,  ///< no camera frame
  kDiskFull,        ///< the database cannot grow (done by the database's owner, not the twin)
};
inline constexpr FaultKind kAllFaultKinds[] = {
    FaultKind::kGnssOutage,     FaultKind::kRtkFloat,  FaultKind::kImuFreeze,
    FaultKind::kSlipPatch,      FaultKind::kLiftStall, FaultKind::kAnalyzerSilent,
    FaultKind::kCameraBlackout, FaultKind::kDiskFull};
/// gnss_outage, rtk_float, imu_freeze, slip_patch, lift_stall, analyzer_silent,
/// camera_blackout, disk_full.
const char* to_string(FaultKind kind);
std::optional<FaultKind> fault_kind_from_string(std::string_view text);

/// One fault of a schedule: what, when and for how long. When: `at_s` after
/// the mission's start, or, with `phase` set, `at_s` after the mission
/// enters that state for the `occurrence`-th time (the second ring's
/// sampling: phase "sampling", occurrence 2).
struct FaultSpec {
  FaultKind kind = FaultKind::kGnssOutage;
  /// "" (the mission's start) or a mission state: positioning, navigating,
  /// targeting, sampling, returning.
  std::string phase;
  int occurrence = 1;        ///< which entry into `phase` [1, ...]
  double at_s = 0.0;         ///< after the mission's start or the phase's entry [s]
  double duration_s = 30.0;  ///< in force this long; 0: to the end of the run [s]
  double slip = 0.5;         ///< slip_patch: the tracks' slip ratio on the patch [0.05, 0.9]

  std::vector<std::string> validate() const;
  /// "gnss_outage at sampling #2 + 20 s for 30 s".
  std::string describe() const;
};

/// The mission states a fault may be tied to.
inline constexpr const char* kFaultPhases[] = {"positioning", "navigating", "targeting", "sampling",
                                               "returning"};

}  // namespace we::sim
