#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace we::server {

/// The WebSocket's channels (docs/websocket.md). Telemetry, mission and
/// costmap are state: conflated per client (a slow phone gets the newest,
/// never a backlog). Events and gas samples are never dropped.
enum class WsChannel { kTelemetry, kEvents, kMission, kGas, kCostmap };
inline constexpr std::array<std::string_view, 5> kWsChannelNames = {"telemetry", "events",
                                                                    "mission", "gas", "costmap"};
/// The subprotocol the server speaks (Sec-WebSocket-Protocol).
inline constexpr std::string_view kWsProtocol = "wetexplorer.v1";
/// Close codes besides RFC 6455's (1001 going away at shutdown, 1008 for a
/// login that failed, expired or was revoked, 1009 a message too big).
inline constexpr std::uint16_t kWsCloseTooSlow = 4001;  ///< resume from GET /api/v1/events

/// A connected WebSocket client as the hub sees it: the HTTP side's
/// session implements it, so the API (which broadcasts) does not depend on
/// the transport. Every call is thread-safe and never blocks on a socket.
class HubClient {
 public:
  virtual ~HubClient() = default;
  /// Queues a frame of a conflated channel, replacing one of that channel still waiting.
  virtual void send_state(WsChannel channel, std::shared_ptr<const std::string> message) = 0;
  /// Queues a message of a reliable channel (in order, never dropped).
  virtual void send_reliable(WsChannel channel, std::shared_ptr<const std::string> message) = 0;
  /// Sends a close frame ("going away").
  virtual void close() = 0;
  /// Closes with 1008 "token revoked" when the client runs on token
  /// `token_id` (or, token_id 0, on any token of `user_id`).
  virtual void close_if_revoked(std::int64_t token_id, std::int64_t user_id) = 0;
};

/// The set of connected WebSocket clients (Beast chat-multi's shared_state):
/// one serialized message is shared by every session; each session queues it
/// on its own strand, so a slow phone never blocks the others or the robot.
class TelemetryHub {
 public:
  void join(const std::shared_ptr<HubClient>& client);
  void leave(const HubClient* client);
  /// Sends a frame of a conflated channel (telemetry, mission, costmap) to
  /// every session subscribed to it. Never blocks on a socket.
  void broadcast_state(WsChannel channel, const std::shared_ptr<const std::string>& message);
  /// Sends a message of a reliable channel (gas) to every session
  /// subscribed to it, never dropped.
  void broadcast_reliable(WsChannel channel, const std::shared_ptr<const std::string>& message);
  /// Sends an event to every session (never dropped) and keeps it, so a
  /// client that joins later first gets the most recent events, in order.
  void broadcast_event(const std::shared_ptr<const std::string>& message);
  /// Sends a close frame ("going away") to every session.
  void close_all();
  /// Closes the sessions on token `token_id` (0: on any token of `user_id`).
  void close_revoked(std::int64_t token_id, std::int64_t user_id);
  std::size_t size() const;
  std::uint64_t dropped() const { return dropped_.load(); }
  void count_dropped(std::uint64_t n) { dropped_ += n; }

 private:
  /// Queues `message` on every client; the clients it locked go into
  /// `held`, to be released after mutex_ (declare `held` before the lock).
  void send_reliable_locked(WsChannel channel, const std::shared_ptr<const std::string>& message,
                            std::vector<std::shared_ptr<HubClient>>& held);

  mutable std::mutex mutex_;
  std::unordered_map<const HubClient*, std::weak_ptr<HubClient>> sessions_;
  std::deque<std::shared_ptr<const std::string>> recent_events_;
  static constexpr std::size_t kRecentEvents = 20;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace we::server
