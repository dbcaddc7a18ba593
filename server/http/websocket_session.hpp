#pragma once

#include <array>
#include <bitset>
#include <chrono>
#include <deque>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

#include "server/api/access.hpp"
#include "server/api/beast.hpp"
#include "server/api/server_context.hpp"
#include "server/http/flex_stream.hpp"

namespace we::server {

/// One WebSocket client of /api/v1/ws (protocol v1, docs/websocket.md).
/// Writes go out one at a time on the session's strand; conflated channels
/// keep only their newest frame, reliable messages (events, gas samples,
/// acknowledgements) are kept in order and never dropped: a client that
/// lets ws_queue_limit of them pile up is closed with 4001 "too slow".
///
/// A client authenticates by the upgrade (the login cookie or a Bearer
/// header) or by its first message {"type": "auth", "token": T} within
/// kAuthTimeout; before that only "auth" and "estop" are understood. A
/// session whose token expires or is revoked is closed with 1008. Teleop
/// twists (operators) carry a 300 ms dead-man: when none follows in
/// kTeleopDeadman the session commands zero, and on close too.
class WebSocketSession : public HubClient, public std::enable_shared_from_this<WebSocketSession> {
 public:
  static constexpr std::chrono::seconds kAuthTimeout{10};
  static constexpr std::chrono::milliseconds kTeleopDeadman{300};
  WebSocketSession(FlexStream&& stream, ServerContext& ctx, Caller caller, std::string token);
  ~WebSocketSession();

  void run(Request req);
  void send_state(WsChannel channel, std::shared_ptr<const std::string> message) override;
  void send_reliable(WsChannel channel, std::shared_ptr<const std::string> message) override;
  void close() override;
  void close_if_revoked(std::int64_t token_id, std::int64_t user_id) override;

 private:
  void on_accept(beast::error_code ec);
  /// Joins the hub and says hello: the client is caller_.who from now on.
  void admit();
  void close_with(std::uint16_t code, const std::string& reason);
  void check_token();
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  /// One client message (parsed); answers with an ack or an error.
  void handle(const nlohmann::json& msg);
  /// {"type": "ack", "id", "ok", "message"} and the members of `extra`
  /// (an object, or null for none).
  void ack(const nlohmann::json& id, bool ok, const std::string& message);
  void ack(const nlohmann::json& id, bool ok, const std::string& message,
           const nlohmann::json& extra);
  void teleop(const nlohmann::json& msg);
  void stop_teleop();
  void queue_reliable(std::shared_ptr<const std::string> message);
  void queue_state(WsChannel channel, std::shared_ptr<const std::string> message);
  void write_next();
  void on_write(beast::error_code ec, std::size_t bytes);
  bool subscribed(WsChannel c) const { return subscribed_.test(static_cast<std::size_t>(c)); }

  websocket::stream<FlexStream> ws_;
  beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> reliable_;
  /// The newest frame of each conflated channel not yet written.
  std::array<std::shared_ptr<const std::string>, kWsChannelNames.size()> state_;
  std::shared_ptr<const std::string> writing_;  ///< kept alive while it is written
  ServerContext& ctx_;
  ConnectionSlot slot_{ctx_};
  Caller caller_;      ///< who is set once, before the session joins the hub
  std::string token_;  ///< re-checked now and then (a revocation from another process)
  net::steady_timer auth_timer_;
  net::steady_timer teleop_timer_;
  bool teleop_active_ = false;
  std::bitset<kWsChannelNames.size()> subscribed_{0b00011};  ///< telemetry, events
  std::chrono::steady_clock::time_point next_check_{};
  std::chrono::steady_clock::time_point next_lookup_{};
  bool accepted_ = false;
  bool closing_ = false;
};

}  // namespace we::server
