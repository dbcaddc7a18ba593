#pragma once

#include <optional>

#include "robot/time/clock.hpp"

namespace we::hal {

struct BatterySample {
  time::Time stamp{0};
  double voltage_v = 0.0;
  double current_a = 0.0;        ///< discharge current [A]
  double state_of_charge = 0.0;  ///< [0, 1]
};

class Battery {
 public:
  virtual ~Battery() = default;
  virtual std::optional<BatterySample> poll() = 0;
};

}  // namespace we::hal
