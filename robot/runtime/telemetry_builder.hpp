#pragma once

#include <optional>

#include "robot/hal/drivers/gnss_decoder.hpp"
#include "robot/navigation/navigator.hpp"
#include "robot/runtime/ring_perception.hpp"
#include "robot/runtime/types.hpp"
#include "robot/time/clock.hpp"

namespace we::runtime {

/// The parts of a telemetry snapshot that are a copy of one component's
/// state, as pure functions (no loop state, no clock): the loop's
/// on_telemetry gathers the components and calls these.

/// The navigator's status as the API names it (phases, outcomes and
/// targeting as strings).
NavigationTelemetry navigation_telemetry(const navigation::NavStatus& status);

/// The receiver's newest fix and moving-base heading; the heading is valid
/// only when the receiver says so and RTK is fixed.
void add_gnss(const std::optional<hal::drivers::UbxNavPvt>& pvt,
              const std::optional<hal::drivers::UbxRelPosNed>& relpos, Telemetry& t);

/// The last collar the target camera saw; its age from the capture to `now`.
void add_perception(const RingObservation& o, time::Time now, Telemetry& t);

}  // namespace we::runtime
