#include "robot/time/clock.hpp"

#include <stdexcept>
#include <string>

namespace we::time {

void SimClock::advance_to(Time t) {
  const auto cur = ns_.load(std::memory_order_acquire);
  if (t.count() < cur) {
    throw std::logic_error("SimClock: cannot go back from " + std::to_string(cur) + " ns to " +
                           std::to_string(t.count()) + " ns");
  }
  ns_.store(t.count(), std::memory_order_release);
}

}  // namespace we::time
