#pragma once

#include <cstdint>
#include <vector>

namespace we::hal {

/// The serial line to the lift's STM32 controller: raw bytes both ways
/// (lift_protocol.hpp frames them). Non-blocking.
class LiftLink {
 public:
  virtual ~LiftLink() = default;
  virtual void write(const std::vector<std::uint8_t>& bytes) = 0;
  /// Bytes received since the last read.
  virtual std::vector<std::uint8_t> read() = 0;
};

}  // namespace we::hal
