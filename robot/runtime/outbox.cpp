#include "robot/runtime/outbox.hpp"

#include <mutex>
#include <vector>

#include "robot/runtime/robot_shared.hpp"

namespace we::runtime {

void Outbox::emit(EventLevel level, std::string kind, std::string message, time::Time now) {
  Event e{time::to_seconds(now), level, std::move(kind), std::move(message), next_event_seq_++};
  std::vector<RobotHandle::EventFn> subs;
  {
    std::lock_guard lock(shared_.mutex);
    for (const auto& [id, fn] : shared_.event_subs) subs.push_back(fn);
  }
  for (const auto& fn : subs) fn(e);
  offer(EventRecord{std::move(e)});
}

void Outbox::offer(Record record) {
  if (sink_ != nullptr && !sink_->offer(std::move(record))) ++dropped_;
}

std::uint64_t Outbox::take_new_drops() {
  const auto n = dropped_ - reported_;
  reported_ = dropped_;
  return n;
}

}  // namespace we::runtime
