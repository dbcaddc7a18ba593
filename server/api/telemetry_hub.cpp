#include "server/api/telemetry_hub.hpp"

#include <vector>

namespace we::server {

void TelemetryHub::join(const std::shared_ptr<HubClient>& session) {
  // The history is queued under the lock that broadcast_event() holds while
  // it queues, so a new client gets every event once and in order: those
  // before it joined from the history, the rest live. Queuing only posts.
  std::lock_guard lock(mutex_);
  sessions_[session.get()] = session;
  for (const auto& m : recent_events_) session->send_reliable(WsChannel::kEvents, m);
}

// The reliable sends queue under the lock (so every client gets them in one
// order), but the clients locked for it are released only after it: one of
// them may have lost every other owner meanwhile (its socket closed), and
// its destructor leaves the hub, which takes this lock.
void TelemetryHub::broadcast_event(const std::shared_ptr<const std::string>& message) {
  std::vector<std::shared_ptr<HubClient>> held;
  std::lock_guard lock(mutex_);
  recent_events_.push_back(message);
  if (recent_events_.size() > kRecentEvents) recent_events_.pop_front();
  send_reliable_locked(WsChannel::kEvents, message, held);
}

void TelemetryHub::broadcast_reliable(WsChannel channel,
                                      const std::shared_ptr<const std::string>& message) {
  std::vector<std::shared_ptr<HubClient>> held;
  std::lock_guard lock(mutex_);  // in order with the events
  send_reliable_locked(channel, message, held);
}

void TelemetryHub::send_reliable_locked(WsChannel channel,
                                        const std::shared_ptr<const std::string>& message,
                                        std::vector<std::shared_ptr<HubClient>>& held) {
  held.reserve(sessions_.size());
  for (const auto& [raw, weak] : sessions_) {
    if (auto s = weak.lock()) {
      s->send_reliable(channel, message);
      held.push_back(std::move(s));
    }
  }
}

void TelemetryHub::leave(const HubClient* session) {
  std::lock_guard lock(mutex_);
  sessions_.erase(session);
}

void TelemetryHub::broadcast_state(WsChannel channel,
                                   const std::shared_ptr<const std::string>& message) {
  // Copy the pointers out under the lock and send outside it.
  std::vector<std::weak_ptr<HubClient>> targets;
  {
    std::lock_guard lock(mutex_);
    targets.reserve(sessions_.size());
    for (const auto& [raw, weak] : sessions_) targets.push_back(weak);
  }
  for (const auto& w : targets) {
    if (auto s = w.lock()) s->send_state(channel, message);
  }
}

void TelemetryHub::close_all() {
  std::vector<std::weak_ptr<HubClient>> targets;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [raw, weak] : sessions_) targets.push_back(weak);
  }
  for (const auto& w : targets) {
    if (auto s = w.lock()) s->close();
  }
}

void TelemetryHub::close_revoked(std::int64_t token_id, std::int64_t user_id) {
  std::vector<std::shared_ptr<HubClient>> targets;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [raw, weak] : sessions_)
      if (auto s = weak.lock()) targets.push_back(std::move(s));
  }
  for (const auto& s : targets) s->close_if_revoked(token_id, user_id);
}

std::size_t TelemetryHub::size() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

}  // namespace we::server
