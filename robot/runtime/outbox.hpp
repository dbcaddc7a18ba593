#pragma once

#include <cstdint>
#include <string>

#include "robot/runtime/types.hpp"
#include "robot/time/clock.hpp"

namespace we::runtime {

struct RobotShared;

/// Where every part of the loop sends what it has to say: events go to the
/// handles' subscribers and, like every record, to the RecordSink. Loop
/// thread only; never blocks (the sink's offer() does not).
class Outbox {
 public:
  /// `shared` and `sink` (may be null: nothing stored) outlive the outbox.
  Outbox(RobotShared& shared, RecordSink* sink)
      : shared_(shared), sink_(sink), next_event_seq_(sink ? sink->first_event_seq() : 1) {}

  void emit(EventLevel level, std::string kind, std::string message, time::Time now);
  void offer(Record record);

  /// Records the sink refused since the start.
  std::uint64_t dropped() const { return dropped_; }
  /// Refusals since the previous call (one storage warning per batch).
  std::uint64_t take_new_drops();
  RecordSink* sink() const { return sink_; }

 private:
  RobotShared& shared_;
  RecordSink* sink_;
  std::uint64_t dropped_ = 0;
  std::uint64_t reported_ = 0;
  std::uint64_t next_event_seq_;  ///< Event::seq of the next emit()
};

}  // namespace we::runtime
