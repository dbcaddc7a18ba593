#include "robot/sim/sim_faults.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>

#include "robot/common/checks.hpp"

namespace we::sim {

const char* to_string(FaultKind kind) {
  switch (kind) {
    case FaultKind::kGnssOutage:
      return "gnss_outage";
    case FaultKind::kRtkFloat:
      return "rtk_float";
    case FaultKind::kImuFreeze:
      return "imu_freeze";
    case FaultKind::kSlipPatch:
      return "slip_patch";
    case FaultKind::kLiftStall:
      return "lift_stall";
    case FaultKind::kAnalyzerSilent:
      return "analyzer_silent";
    case FaultKind::kCameraBlackout:
      return "camera_blackout";
    case FaultKind::kDiskFull:
      return "disk_full";
  }
  return "unknown";
}

std::optional<FaultKind> fault_kind_from_string(std::string_view text) {
  for (const auto k : kAllFaultKinds)
    if (text == to_string(k)) return k;
  return std::nullopt;
}

std::vector<std::string> FaultSpec::validate() const {
  std::vector<std::string> errors;
  if (!phase.empty() &&
      std::find_if(std::begin(kFaultPhases), std::end(kFaultPhases),
                   [&](const char* p) { return phase == p; }) == std::end(kFaultPhases)) {
    errors.push_back(
        "phase: must be one of positioning, navigating, targeting, sampling, "
        "returning or empty (got '" +
        phase + "')");
  }
  if (occurrence < 1) common::fail(errors, "occurrence", "must be >= 1", occurrence);
  common::require_non_negative(errors, "at_s", at_s);
  common::require_non_negative(errors, "duration_s", duration_s);
  if (!(slip >= 0.05 && slip <= 0.9))
    common::fail(errors, "slip", "must be within [0.05, 0.9]", slip);
  return errors;
}

std::string FaultSpec::describe() const {
  std::ostringstream s;
  s << to_string(kind) << " at ";
  if (phase.empty()) {
    s << "the start";
  } else {
    s << phase << " #" << occurrence;
  }
  s << " + " << at_s << " s for ";
  if (duration_s > 0.0) {
    s << duration_s << " s";
  } else {
    s << "good";
  }
  return s.str();
}

}  // namespace we::sim
